"""Progress of a long step, as lines a user sees on the terminal while a stage runs.

A stage's log goes to its file (``wrivinder.logs``); these lines go there too and, through
the ``wrivinder.progress`` logger, to the terminal. A step reports how far it is when it can
(splat iterations, searched templates) and a heartbeat thread writes a line at least every
``every_s`` seconds even while a C++ call (SfM matching) gives no count."""

import logging
import threading
import time

log = logging.getLogger("wrivinder.progress")
EVERY_S = 30.0


def _minutes(seconds: float) -> str:
    return f"{seconds / 60:.1f} min" if seconds >= 60 else f"{seconds:.0f} s"


class Progress:
    """``with Progress("splat training", total=2500, unit="steps") as p: ... p.update()``."""

    def __init__(self, what: str, total: float | None = None, unit: str = "", every_s: float = EVERY_S):
        self.what, self.total, self.unit, self.every_s = what, total, unit, every_s
        self.done = 0.0
        self.note = ""
        self._stop = threading.Event()
        self._lock = threading.Lock()
        self._last_line = 0.0
        self._start = 0.0

    def __enter__(self):
        self._start = self._last_line = time.monotonic()
        log.info("%s: started", self.what)
        self._thread = threading.Thread(target=self._heartbeat, daemon=True)
        self._thread.start()
        return self

    def update(self, n: float = 1, note: str = "") -> None:
        """``n`` more units done; ``note`` (e.g. the loss) is shown on the next line."""
        with self._lock:
            self.done += n
            self.note = note or self.note
        if time.monotonic() - self._last_line >= self.every_s:
            self._line()

    def _line(self) -> None:
        with self._lock:
            now = time.monotonic()
            self._last_line = now
            elapsed = now - self._start
            text = f"{self.what}: {_minutes(elapsed)} so far"
            if self.total:
                share = min(self.done / self.total, 1.0)
                text = f"{self.what}: {self.done:.0f}/{self.total:.0f} {self.unit} ({share:.0%}), {_minutes(elapsed)}"
                if 0 < share < 1:
                    text += f", about {_minutes(elapsed * (1 - share) / share)} left"
            if self.note:
                text += f" ({self.note})"
        log.info("%s", text)

    def _heartbeat(self) -> None:
        while not self._stop.wait(1.0):
            if time.monotonic() - self._last_line >= self.every_s:
                self._line()

    def __exit__(self, kind, value, traceback):
        self._stop.set()
        self._thread.join()
        elapsed = time.monotonic() - self._start
        log.info("%s: %s in %s", self.what, "done" if kind is None else "stopped", _minutes(elapsed))
        return False
