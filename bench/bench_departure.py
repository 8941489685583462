"""Step rate of ``maxaccel/IntersectionDeparture-v0`` beside highway-env's ``intersection-v2``, in one run.

Usage::

    .venv/bin/python bench/bench_departure.py [--steps 2000] [--rounds 3] [--profile]

Both envs run single-process with random actions (seeded), in interleaved rounds (A B A B ...), so
machine drift hits both alike; resets are included in the time (an episode ends -> reset).
Reported: env steps/s per env (median over rounds), the ratio, and the targets
(>= 200 steps/s, >= 5x intersection-v2). ``--profile`` prints the top functions of a cProfile run
of the departure env.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import envs  # noqa: E402,F401

DEPARTURE = "maxaccel/IntersectionDeparture-v0"
REFERENCE = "intersection-v2"


def rate(env_id: str, steps: int, seed: int, config: dict[str, Any] | None = None) -> float:
    """Env steps per second over ``steps`` random-action steps (resets included)."""
    env = gym.make(env_id, config=config or {})
    env.action_space.seed(seed)
    env.reset(seed=seed)
    episode = 0
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            episode += 1
            env.reset(seed=seed + episode)
    dt = time.perf_counter() - t0
    env.close()
    return steps / dt


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000, help="departure steps per round")
    parser.add_argument("--reference-steps", type=int, default=200, help="intersection-v2 steps per round")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    ours, ref = [], []
    for r in range(args.rounds):
        ours.append(rate(DEPARTURE, args.steps, seed=r))
        ref.append(rate(REFERENCE, args.reference_steps, seed=r))
        print(f"round {r}: {DEPARTURE} {ours[-1]:.0f} steps/s, {REFERENCE} {ref[-1]:.1f} steps/s", flush=True)
    m_ours, m_ref = statistics.median(ours), statistics.median(ref)
    print(f"median: {DEPARTURE} {m_ours:.0f} steps/s; {REFERENCE} {m_ref:.1f} steps/s; ratio {m_ours / m_ref:.1f}x")
    print(f"targets: >= 200 steps/s {'met' if m_ours >= 200 else 'MISSED'}; "
          f">= 5x {REFERENCE} {'met' if m_ours >= 5 * m_ref else 'MISSED'}")
    if args.profile:
        prof = cProfile.Profile()
        prof.enable()
        rate(DEPARTURE, args.steps, seed=99)
        prof.disable()
        pstats.Stats(prof).sort_stats("tottime").print_stats(15)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
