"""The bar that ``progress=True`` draws: tqdm's when tqdm is installed,
else one line of text on ``sys.stderr`` redrawn in place."""

import sys
import time


class Bar:
    """Receives the library's progress: ``start``, ``update``, ``close``."""

    def __init__(self):
        self._tqdm = None
        self._label = ""
        self._total = 0
        self._start = time.monotonic()

    def start(self, label, total):
        self._label, self._total, self._start = label, total, time.monotonic()
        try:
            from tqdm.auto import tqdm
        except ImportError:
            self.update(0)
            return
        self._tqdm = tqdm(total=total or None, desc=label, file=sys.stderr, leave=False)

    def update(self, done):
        if self._tqdm is not None:
            self._tqdm.n = done
            self._tqdm.refresh()
            return
        seconds = time.monotonic() - self._start
        if not self._total:  # an open-ended task: the count alone
            sys.stderr.write(f"\r{self._label}: {done}  {seconds:.1f} s")
            sys.stderr.flush()
            return
        width = 30
        filled = width * done // self._total if self._total else 0
        bar = "=" * filled + (">" if filled < width else "") + " " * max(width - filled - 1, 0)
        sys.stderr.write(f"\r{self._label} [{bar}] {done}/{self._total}  {seconds:.1f} s")
        sys.stderr.flush()

    def close(self):
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
        else:
            sys.stderr.write("\n")
            sys.stderr.flush()
