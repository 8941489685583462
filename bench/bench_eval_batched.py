"""Evaluation speed: a trained policy's episodes one at a time against batched (agents.evaluate.run_episodes_batched).

Usage::

    .venv/bin/python bench/bench_eval_batched.py [--episodes 500] [--split standard] [--rounds 2]

Runs ``shipped:realistic-ppo`` on the split's first published seeds with ``batch=1`` and ``batch=64``,
alternating, torch at one thread; prints episodes per second of each and their ratio, and whether the two gave
the same outcomes (success, crash, safe success, steps) in every episode.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> int:
    import torch

    from agents.evaluate import resolve_actor, run_episodes
    from envs.departure.splits import SPLITS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--split", default="standard", choices=list(SPLITS))
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    torch.set_num_threads(1)
    actor, env_id, kwargs = resolve_actor("shipped:realistic-ppo", None, {"config": {"split": args.split}})
    seeds = [SPLITS[args.split].eval_seeds.start]
    run_episodes(actor, env_id, kwargs, seeds, 64, batch=64)  # compile and warm up
    times: dict[int, list[float]] = {1: [], 64: []}
    results = {}
    for _ in range(args.rounds):
        for batch in (1, 64):
            t0 = time.perf_counter()
            results[batch] = run_episodes(actor, env_id, kwargs, seeds, args.episodes, batch=batch)
            times[batch].append(time.perf_counter() - t0)
    keys = ("success", "crashed", "safe_success", "steps")
    same = sum(all(getattr(a, k) == getattr(b, k) for k in keys) for a, b in zip(results[1], results[64], strict=True))
    rate = {b: args.episodes / min(t) for b, t in times.items()}
    print(f"{args.split}, {args.episodes} episodes, best of {args.rounds}: one at a time {rate[1]:.0f} ep/s, "
          f"batch 64 {rate[64]:.0f} ep/s, ratio {rate[64] / rate[1]:.1f}x; same outcomes {same}/{args.episodes}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
