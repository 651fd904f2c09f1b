"""One progress line per loop, in a terminal and in a saved notebook alike.

In a notebook kernel a tqdm bar on standard error leaves every intermediate state (and a
warning when ipywidgets is missing) in the saved output. :class:`Progress` instead shows one
line through an IPython display handle and rewrites it in place, so the executed notebook keeps
only the final line (``seeds: 5/5 in 41 s``). In a terminal it is a plain tqdm bar; elsewhere
(worker processes, whose standard error a notebook kernel would otherwise collect, and logs) it
shows nothing.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterable, Iterator
from typing import Any, TypeVar

T = TypeVar("T")


def _in_kernel() -> bool:
    try:
        from IPython import get_ipython
    except ImportError:
        return False
    shell = get_ipython()
    return shell is not None and getattr(shell, "kernel", None) is not None


class Progress:
    """Counts finished items of a loop of known length.

    Args:
        total: number of items.
        desc: what is counted, shown first on the line.
        disable: show nothing (e.g. inside worker processes).
        mininterval: [s] least time between two refreshes of the line.
    """

    def __init__(self, total: int, desc: str = "", *, disable: bool = False, mininterval: float = 1.0):
        self.total, self.desc, self.n = int(total), desc, 0
        self._t0 = self._last = time.perf_counter()
        self._min = float(mininterval)
        self._handle = self._bar = None
        if disable:
            return
        if _in_kernel():
            from IPython.display import display
            self._handle = display(self._text(), display_id=True)
        elif sys.stderr is not None and sys.stderr.isatty():
            from tqdm import tqdm
            self._bar = tqdm(total=self.total, desc=desc, mininterval=mininterval)

    def _text(self):
        from IPython.display import Pretty
        return Pretty(f"{self.desc}: {self.n}/{self.total} in {time.perf_counter() - self._t0:.0f} s")

    def update(self, n: int = 1) -> None:
        self.n += n
        if self._bar is not None:
            self._bar.update(n)
        elif self._handle is not None:
            now = time.perf_counter()
            if now - self._last >= self._min or self.n >= self.total:
                self._handle.update(self._text())
                self._last = now

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self._handle is not None:
            self._handle.update(self._text())

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def progress(items: Iterable[T], desc: str = "", *, total: int | None = None, disable: bool = False,
             mininterval: float = 1.0) -> Iterator[T]:
    """Iterate over ``items`` while a :class:`Progress` line counts them."""
    items = list(items) if total is None and not hasattr(items, "__len__") else items
    n = len(items) if total is None else total  # type: ignore[arg-type]
    with Progress(n, desc, disable=disable, mininterval=mininterval) as bar:
        for x in items:
            yield x
            bar.update()


__all__ = ["Progress", "progress"]
