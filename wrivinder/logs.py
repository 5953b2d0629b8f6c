"""Send a stage's logging (and the C++ libraries' stderr) to its log file; report a bad-input
error as one clear line and a non-zero exit instead of a traceback."""

import logging
import os
import sys
from contextlib import contextmanager
from pathlib import Path

from .errors import InputError, StageError

FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


@contextmanager
def logging_to(path, level=logging.INFO):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    log = logging.getLogger("wrivinder")
    root = logging.getLogger()
    sys.stderr.flush()
    saved_fd = os.dup(2)
    with open(path, "a", buffering=1) as log_file:
        os.dup2(log_file.fileno(), 2)  # pycolmap/glog and open3d write to fd 2
        handler = logging.StreamHandler(log_file)
        handler.setFormatter(logging.Formatter(FORMAT))
        root.addHandler(handler)
        root.setLevel(level)
        failure = None
        try:
            yield log
        except (InputError, StageError) as err:
            log.error("%s", err)
            failure = err
        except BaseException:
            log.exception("stage failed")
            raise
        finally:
            sys.stderr.flush()
            os.dup2(saved_fd, 2)
            os.close(saved_fd)
            root.removeHandler(handler)
    if failure is not None:
        print(f"wrivinder error: {failure}", file=sys.stderr)
        raise SystemExit(1) from failure
