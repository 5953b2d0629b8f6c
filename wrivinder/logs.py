"""Send a stage's logging (and the C++ libraries' stderr) to its log file; report a bad-input
error as one clear line and a non-zero exit instead of a traceback. The terminal gets the
stage's start and end and its progress lines (``wrivinder.progress``), nothing else."""

import logging
import os
import sys
import time
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError, StageError
from .progress import log as progress_log

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def run_label(log_path: Path) -> str:
    """'R1 splat' for results/R1/logs/splat.log, 'V2/models/1 dtm' for a model's run folder."""
    run = log_path.parent.parent.parts
    start = len(run) - run[::-1].index("results") if "results" in run else len(run) - 1
    return f"{'/'.join(run[start:]) or log_path.parent.parent.name} {log_path.stem}"


def _terminal_handler(fd: int, label: str) -> logging.Handler:
    handler = logging.StreamHandler(os.fdopen(os.dup(fd), "w", buffering=1))
    handler.setFormatter(logging.Formatter(f"%(asctime)s [{label}] %(message)s", "%H:%M:%S"))
    handler.addFilter(lambda record: record.name == progress_log.name)
    return handler


@contextmanager
def logging_to(path, level=logging.INFO):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    log = logging.getLogger("wrivinder")
    root = logging.getLogger()
    sys.stderr.flush()
    saved_fd = os.dup(2)
    terminal = _terminal_handler(saved_fd, run_label(path))
    started = time.monotonic()
    with open(path, "a", buffering=1) as log_file:
        os.dup2(log_file.fileno(), 2)  # pycolmap/glog and open3d write to fd 2
        handler = logging.StreamHandler(log_file)
        handler.setFormatter(logging.Formatter(FORMAT))
        for h in (handler, terminal):
            root.addHandler(h)
        root.setLevel(level)
        progress_log.info("started (log: %s)", path)
        failure = None
        try:
            yield log
            progress_log.info("done in %.0f s", time.monotonic() - started)
        except (InputError, StageError) as err:
            log.error("%s", err)
            failure = err
        except BaseException:
            log.exception("stage failed")
            progress_log.info("failed after %.0f s, see %s", time.monotonic() - started, path)
            raise
        finally:
            sys.stderr.flush()
            os.dup2(saved_fd, 2)
            os.close(saved_fd)
            for h in (handler, terminal):
                root.removeHandler(h)
            terminal.close()
    if failure is not None:
        print(f"wrivinder error: {failure}", file=sys.stderr)
        raise SystemExit(1) from failure
