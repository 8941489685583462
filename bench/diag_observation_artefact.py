"""Diagnostic: is the stock-trained PPO's failure under realistic limits physics, or its a_max feature?

Usage: ``.venv/bin/python bench/diag_observation_artefact.py`` (about 1-2 min on 2 cores).

The shipped ``stock-ppo`` was trained in stock mode, where the observation's ``a_max`` feature is
always 1.0 (5 m/s² / 5); its VecNormalize statistics therefore hold a near-zero variance for it,
and under realistic limits the normalized feature saturates. The design, fixed before running: the
policy under realistic limits (its own env kwargs, so the paper's Eq. 3 limits it was trained and
evaluated with), with the ``a_max`` feature as observed and pinned to its stock value 1.0; 200
episodes per cell on the experiment's held-out evaluation seeds 100000..100199; deterministic
actions; the training distribution and two of the experiment's test conditions. If the physics
caused the collisions, pinning the feature would not remove them. Writes
``docs/results/observation_artefact.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from agents.evaluate import resolve_actor, run_episodes, summarize  # noqa: E402
from envs.departure.observation import EGO_FEATURES  # noqa: E402

CONDITIONS: dict[str, dict[str, Any]] = {
    "training_distribution": {},
    "uphill_car": {"ego_category": "V1", "ego_load_kg": 0, "grade_pct": 8.0},
    "uphill_loaded_v3": {"ego_category": "V3", "ego_load_kg": 24925, "grade_pct": 6.0},
}
EPISODES = 200
SEEDS = [100_000]
#: index of the a_max feature in the default observation (the ego features come first, in layout order)
A_MAX_INDEX = sum(f.size for name, f in EGO_FEATURES.items() if list(EGO_FEATURES).index(name)
                  < list(EGO_FEATURES).index("a_max"))


class Pinned:
    """The policy, seeing the a_max feature pinned to its stock-mode value 1.0."""

    def __init__(self, inner: Any) -> None:
        self.inner = inner

    def check_env(self, env: Any) -> None:
        self.inner.check_env(env)

    def __call__(self, obs: Any, info: Any = None) -> Any:
        obs = np.array(obs, copy=True)
        obs[A_MAX_INDEX] = 1.0
        return self.inner(obs, info)


def main() -> int:
    actor, env_id, kwargs = resolve_actor("shipped:stock-ppo", None, None)
    out: dict[str, Any] = {"command": "python bench/diag_observation_artefact.py", "policy": "shipped:stock-ppo",
                           "episodes": EPISODES, "seeds": SEEDS, "a_max_index": A_MAX_INDEX, "cells": {}}
    for name, condition in CONDITIONS.items():
        for pinned in (False, True):
            config = {**kwargs["config"], **condition, "acceleration_limits": "realistic"}
            summary = summarize(run_episodes(Pinned(actor) if pinned else actor, env_id, {**kwargs, "config": config},
                                             SEEDS, EPISODES))
            cell = f"{name}/{'a_max pinned to 1.0' if pinned else 'a_max as observed'}"
            out["cells"][cell] = {m: summary[m] for m in ("success_rate", "collision_rate")}
            print(cell, out["cells"][cell], flush=True)
    path = ROOT / "docs" / "results" / "observation_artefact.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print("wrote", path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
