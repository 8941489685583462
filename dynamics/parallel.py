"""One process pool with a progress bar, for the jobs of many independent speed-ups."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import TypeVar

J = TypeVar("J")
R = TypeVar("R")


def map_with_progress(fn: Callable[[J], R], jobs: Sequence[J], *, workers: int = 1, desc: str = "",
                      unit: str = "run", progress: bool = False, chunksize: int = 4) -> list[R]:
    """``[fn(job) for job in jobs]`` in order, in ``workers`` processes (1: in this one), with a tqdm
    bar (``progress``). ``fn`` must be picklable (a module-level function) for ``workers`` > 1."""
    from tqdm import tqdm

    out: list[R] = []
    with tqdm(total=len(jobs), desc=desc, unit=unit, disable=not progress) as bar:
        if workers <= 1:
            for job in jobs:
                out.append(fn(job))
                bar.update(1)
        else:
            with ProcessPoolExecutor(max_workers=workers) as pool:
                for result in pool.map(fn, jobs, chunksize=chunksize):
                    out.append(result)
                    bar.update(1)
    return out
