"""Process pools for the jobs of many independent speed-ups: in order with a progress bar, or each result
recorded as soon as it completes."""

from __future__ import annotations

import itertools
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, TypeVar

J = TypeVar("J")
R = TypeVar("R")


def map_with_progress(fn: Callable[[J], R], jobs: Sequence[J], *, workers: int = 1, desc: str = "",
                      unit: str = "run", progress: bool = False, chunksize: int = 4) -> list[R]:
    """``[fn(job) for job in jobs]`` in order, in ``workers`` processes (1: in this one), with a tqdm
    bar (``progress``); the workers exit with this process. ``fn`` must be picklable (a module-level function)
    for ``workers`` > 1."""
    from tqdm import tqdm

    out: list[R] = []
    with tqdm(total=len(jobs), desc=desc, unit=unit, disable=not progress) as bar:
        if workers <= 1:
            for job in jobs:
                out.append(fn(job))
                bar.update(1)
        else:
            from dynamics.sweep import lifetime

            with ProcessPoolExecutor(max_workers=workers, initializer=lifetime.die_with_parent,
                                     initargs=(os.getpid(),)) as pool:
                for result in pool.map(fn, jobs, chunksize=chunksize):
                    out.append(result)
                    bar.update(1)
    return out


def record_as_completed(fn: Callable[[J], R], jobs: Sequence[J], workers: int, record: Callable[[R], None]) -> None:
    """``record(fn(job))`` for every job, in ``workers`` processes (1: in this one, in order), each result
    recorded as soon as it completes (so an interrupted run has stored every finished job), with at most
    2 × ``workers`` jobs submitted at a time. The workers exit with this process
    (:func:`dynamics.sweep.lifetime.die_with_parent`). ``fn`` must be picklable for ``workers`` > 1."""
    from dynamics.sweep import lifetime

    if workers <= 1 or len(jobs) <= 1:
        for job in jobs:
            record(fn(job))
        return
    todo = iter(jobs)
    in_flight: set[Future[R]] = set()
    with ProcessPoolExecutor(max_workers=workers, initializer=lifetime.die_with_parent,
                             initargs=(os.getpid(),)) as pool:
        in_flight.update(pool.submit(fn, job) for job in itertools.islice(todo, 2 * workers))
        while in_flight:
            finished, in_flight = wait(in_flight, return_when=FIRST_COMPLETED)
            for fut in finished:
                record(fut.result())
                nxt = next(todo, None)
                if nxt is not None:
                    in_flight.add(pool.submit(fn, nxt))


def record_as_completed_ray(ray: Any, submit: Callable[[J], Any], jobs: Sequence[J],
                            record: Callable[[Any], None]) -> None:
    """:func:`record_as_completed` on a Ray cluster: ``submit(job)`` returns an object ref (a remote call),
    at most 2 × the cluster's CPUs are in flight, and ``record`` gets each result as it completes."""
    n_cpu = max(1, int(ray.cluster_resources().get("CPU", 1)))
    todo = iter(jobs)
    in_flight = [submit(job) for job in itertools.islice(todo, 2 * n_cpu)]
    while in_flight:
        finished, in_flight = ray.wait(in_flight, num_returns=1)
        for ref in finished:
            record(ray.get(ref))
            nxt = next(todo, None)
            if nxt is not None:
                in_flight.append(submit(nxt))
