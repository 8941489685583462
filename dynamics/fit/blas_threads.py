"""Limit the OpenBLAS thread pools of numpy and scipy for a block of code.

The least-squares problems of :mod:`dynamics.fit.eq3` are small (a few thousand rows, <= 100
columns). Here multithreaded OpenBLAS makes them 50-100 times *slower*: on 2 shared cores a
3300 x 81 QR took 1.3 s with 2 threads and 0.02 s with one. :func:`blas_threads` does what
``threadpoolctl`` does, with the standard library only: it finds the OpenBLAS libraries already
loaded into the process (``/proc/self/maps``) and calls their ``*_set_num_threads`` through
ctypes. Where that is not possible (another OS, another BLAS) it does nothing.
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import ParamSpec, TypeVar

P = ParamSpec("P")
R = TypeVar("R")

_PREFIXES = ("scipy_openblas_", "openblas_")
_SUFFIXES = ("64_", "")


def _loaded_openblas() -> list[tuple[Callable[[], int], Callable[[int], None]]]:
    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split()[-1] for line in fh if "openblas" in line.lower() and "/" in line}
    except OSError:
        return []
    found = []
    for path in sorted(paths):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for prefix in _PREFIXES:
            for suffix in _SUFFIXES:
                get = getattr(lib, f"{prefix}get_num_threads{suffix}", None)
                put = getattr(lib, f"{prefix}set_num_threads{suffix}", None)
                if get is not None and put is not None:
                    found.append((get, put))
                    break
            else:
                continue
            break
    return found


@contextmanager
def blas_threads(n: int = 1) -> Iterator[None]:
    """Run the block with at most ``n`` OpenBLAS threads, then restore the previous counts."""
    libs = _loaded_openblas()
    previous = []
    for get, put in libs:
        try:
            previous.append((put, int(get())))
            put(int(n))
        except (OSError, ValueError):  # pragma: no cover - exotic builds
            continue
    try:
        yield
    finally:
        for put, count in previous:
            put(count)


def single_blas_thread(func: Callable[P, R]) -> Callable[P, R]:
    """Decorator: run ``func`` under ``blas_threads(1)``."""

    @functools.wraps(func)
    def wrapper(*args: P.args, **kwargs: P.kwargs) -> R:
        with blas_threads(1):
            return func(*args, **kwargs)

    return wrapper
