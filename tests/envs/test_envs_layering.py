"""Layering: ``envs`` and its environments never load the RL stack (stable-baselines3, torch)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import envs

FORBIDDEN = ("stable_baselines3", "torch")

#: run in a fresh interpreter: which forbidden modules are loaded after each stage
_PROBE = """
import json, sys
from pathlib import Path

import envs
loaded = {"import envs": sorted(m for m in %(forbidden)r if m in sys.modules)}
import gymnasium as gym
for env_id in envs.ENV_IDS:
    for mode in ("stock", "realistic"):
        env = gym.make(env_id, config={"acceleration_limits": mode})
        env.reset(seed=0)
        env.step(env.action_space.sample())
        env.close()
    loaded[env_id] = sorted(m for m in %(forbidden)r if m in sys.modules)
print(json.dumps(loaded))
"""


def test_envs_and_every_env_id_load_neither_sb3_nor_torch():
    out = subprocess.run([sys.executable, "-c", _PROBE % {"forbidden": FORBIDDEN}], capture_output=True, text=True,
                         check=True, env={**os.environ, "SDL_VIDEODRIVER": "dummy"}, timeout=300)
    loaded = json.loads(out.stdout.strip().splitlines()[-1])
    assert set(loaded) == {"import envs", *envs.ENV_IDS}
    assert loaded == {step: [] for step in loaded}


def test_no_module_of_envs_imports_sb3_or_torch_anywhere(import_graph):
    """Static: every import statement of envs/, inside functions too (rendering, audits, ...)."""
    assert import_graph.forbidden(Path(envs.__file__).parent, FORBIDDEN) == []


def test_envs_has_no_import_cycles(import_graph):
    assert import_graph.find_cycle(import_graph.graph(Path(envs.__file__).parent)) is None
