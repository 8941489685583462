"""The shipped policies and the end-to-end demo."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from agents.policies import shipped_names

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", ["realistic-ppo", "stock-ppo"])
def test_shipped_policy_evaluates_on_its_training_distribution(name):
    assert name in shipped_names()
    proc = subprocess.run([sys.executable, "-m", "agents.cli", "evaluate", "--model", f"shipped:{name}",
                           "--episodes", "3", "--json"], capture_output=True, text=True, timeout=300, cwd=REPO)
    assert proc.returncode == 0, proc.stderr[-2000:]
    summary = json.loads(proc.stdout)
    assert {"success_rate", "collision_rate", "time_to_clear_s", "episodes"} <= set(summary)
    assert summary["episodes"] == 3
    meta = json.loads((REPO / "agents" / "policies" / f"{name}.json").read_text())
    limits = "realistic" if name.startswith("realistic") else "stock"
    # trained on a list of splits (one per sub-env): evaluated by default as its training run evaluated
    assert isinstance(meta["config"]["env_kwargs"]["config"]["split"], list)
    assert meta["config"]["eval"]["env_kwargs"]["config"] == {"split": "hard", "acceleration_limits": limits}
    # with the training config's policy interface (action_type) inherited
    assert summary["env_kwargs"] == {"config": {"action_type": "continuous", "split": "hard",
                                                "acceleration_limits": limits}}


def test_demo_runs_end_to_end_and_writes_plots_and_a_gif(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "agents.demo", "--episodes", "2"], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path, env={**__import__("os").environ, "PYTHONPATH": str(REPO)})
    assert proc.returncode == 0, proc.stderr[-2000:]
    out = tmp_path / "demo_output"
    assert (out / "departure_episode.gif").stat().st_size > 1000
    assert (out / "departure_comparison.png").is_file()
    assert "shipped:realistic-ppo" in proc.stdout and "baseline:physics_aware" in proc.stdout
