"""Step rate of ``maxaccel/IntersectionDeparture-v0`` with its own observation and with highway-env's ``Kinematics``.

Usage::

    .venv/bin/python bench/bench_departure_kinematics.py [--steps 10000] [--rounds 2]

One single env per variant, random actions (seeded), resets included (an episode ends -> reset with the next
seed), the kernels loaded from numba's cache and each variant warmed up first, in interleaved rounds (A B A B ...)
so machine drift hits both alike: the default observation (the 74-entry vector) and ``intersection-v2``'s
``Kinematics`` config (15 x 7, :mod:`envs.departure.kinematics`), every other key at its default. Reported: steps
per second of the process's CPU time (other jobs on a shared machine do not count) and of wall time, per round and
the median per variant, and the ratio of the CPU rates.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

ROOT = Path(__file__).resolve().parent
sys.path.insert(0, str(ROOT.parent))
sys.path.insert(0, str(ROOT))

from bench_departure import DEPARTURE  # noqa: E402

import envs  # noqa: E402,F401


def variants() -> dict[str, dict[str, Any]]:
    """The configs timed: the default observation and intersection-v2's Kinematics."""
    kinematics = dict(gym.make("intersection-v2").unwrapped.config["observation"])  # type: ignore[attr-defined]
    return {"default observation (74,)": {}, "Kinematics (15, 7)": {"observation": kinematics}}


def rates(config: dict[str, Any], steps: int, seed: int) -> tuple[float, float]:
    """(steps per CPU second, steps per wall second) over ``steps`` random-action steps, resets included."""
    env = gym.make(DEPARTURE, config=config)
    env.action_space.seed(seed)
    env.reset(seed=seed)
    episode = 0
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            episode += 1
            env.reset(seed=seed + episode)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    env.close()
    return steps / cpu, steps / wall


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000, help="steps per variant and round")
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    configs = variants()
    for config in configs.values():  # compile and warm up outside the timing
        rates(config, 200, seed=0)
    cpu: dict[str, list[float]] = {name: [] for name in configs}
    wall: dict[str, list[float]] = {name: [] for name in configs}
    for r in range(args.rounds):
        for name, config in configs.items():
            c, w = rates(config, args.steps, seed=r)
            cpu[name].append(c)
            wall[name].append(w)
            print(f"round {r}: {name}: {c:.0f} steps per CPU s, {w:.0f} per wall s", flush=True)
    for name in configs:
        print(f"median over {args.rounds} x {args.steps} steps: {name}: {statistics.median(cpu[name]):.0f} steps "
              f"per CPU s, {statistics.median(wall[name]):.0f} per wall s")
    default, kinematics = (statistics.median(cpu[name]) for name in configs)
    print(f"Kinematics / default (CPU): {kinematics / default:.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
