"""Regenerate ``shipped_actions.npz``: for each shipped policy, observations and the deterministic actions of the
SB3 files its run wrote beside ``policy.pt`` (``model.zip`` through ``PPO.load``, ``vecnormalize.pkl`` through
``pickle.load``: SB3's own loading and ``VecNormalize.normalize_obs``).

Run from the repository root after shipping (the run folders named by ``shipped_from`` must exist)::

    .venv/bin/python tests/agents/data/make_shipped_actions.py

Observations: 200 steps of departure episodes (physics-aware baseline on the policy's default evaluation env,
episode seeds 500, 501, …, the first 200 steps) and 100 uniform draws in the observation box (seed 0).
"""

from __future__ import annotations

import pickle
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))


def observations(name: str) -> np.ndarray:
    from agents.baselines import make_baseline
    from agents.evaluate import make_env
    from agents.policies import resolve_policy

    files = resolve_policy(f"shipped:{name}")
    env = make_env(files.env_id, files.env_kwargs)
    actor = make_baseline("physics_aware", files.env_kwargs.get("config"))
    out: list[np.ndarray] = []
    seed = 500
    while len(out) < 200:
        actor.reset()
        obs, info = env.reset(seed=seed)
        done = False
        while not done and len(out) < 200:
            out.append(obs)
            obs, _, terminated, truncated, info = env.step(actor(obs, info))
            done = terminated or truncated
        seed += 1
    box = env.observation_space
    uniform = np.random.default_rng(0).uniform(box.low, box.high, (100, *box.shape)).astype(np.float32)
    return np.concatenate([np.array(out, dtype=np.float32), uniform])


def sb3_actions(name: str, obs: np.ndarray) -> np.ndarray:
    from stable_baselines3 import PPO

    from agents.policies import resolve_policy

    run = ROOT / resolve_policy(f"shipped:{name}").meta["shipped_from"]
    model = PPO.load(str(run / "model.zip"), device="cpu")
    with open(run / "vecnormalize.pkl", "rb") as fh:
        vec = pickle.load(fh)  # noqa: S301 (our own run's file)
    return np.stack([model.predict(vec.normalize_obs(o), deterministic=True)[0] for o in obs])


def main() -> None:
    arrays = {}
    for name in ("realistic-ppo", "stock-ppo"):
        obs = observations(name)
        arrays[f"{name}/obs"], arrays[f"{name}/actions"] = obs, sb3_actions(name, obs)
    np.savez_compressed(Path(__file__).with_name("shipped_actions.npz"), **arrays)


if __name__ == "__main__":
    main()
