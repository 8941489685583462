"""Learnability check: plain SB3 PPO (MlpPolicy) on IntersectionDeparture-v0's default config.

Usage::

    .venv/bin/python bench/ppo_departure_check.py [--steps 150000] [--seed 0] [--config '{}']

4 DummyVecEnv workers, VecNormalize (observations only), n_steps 512, batch 256, lr 3e-4. Every
25k steps: deterministic success / crash rate on 100 held-out seeds (10 000…10 099); at the end on
200. One core, torch with one thread. Not a training pipeline (that is `maxaccel train`).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from agents.evaluate import run_episodes, summarize  # noqa: E402

ENV_ID = "maxaccel/IntersectionDeparture-v0"


def main() -> int:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=150_000)
    parser.add_argument("--seed", type=int, default=0, help="PPO seed (the env workers use seed 0)")
    parser.add_argument("--config", default="{}", help="env config as JSON")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg: dict[str, Any] = json.loads(args.config)
    venv = VecNormalize(make_vec_env(ENV_ID, n_envs=4, seed=0, env_kwargs={"config": cfg}), norm_obs=True,
                        norm_reward=False)

    def evaluate(model: Any, n: int = 100) -> tuple[float, float]:
        def actor(obs: Any, info: Any) -> Any:
            return model.predict(venv.normalize_obs(obs), deterministic=True)[0]

        summary = summarize(run_episodes(actor, ENV_ID, {"config": cfg}, seeds=[10_000], episodes=n))
        return float(summary["success_rate"]), float(summary["collision_rate"])

    t0 = time.time()

    class Every25k(BaseCallback):
        next_eval = 25_000

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_eval:
                self.next_eval += 25_000
                s, c = evaluate(self.model)
                print(f"{self.num_timesteps} steps: success {s:.2f} crash {c:.2f} ({time.time() - t0:.0f} s)",
                      flush=True)
            return True

    model = PPO("MlpPolicy", venv, n_steps=512, batch_size=256, learning_rate=3e-4, gamma=0.99, seed=args.seed,
                verbose=0, device="cpu")
    model.learn(args.steps, callback=Every25k())
    s, c = evaluate(model, 200)
    print(f"final (200 seeds): success {s:.3f} crash {c:.3f} ({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
