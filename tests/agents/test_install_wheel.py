"""The package installs like a package: the wheel, in a fresh venv without the source tree.

Slow (a fresh venv with torch, gymnasium, highway-env, SB3 and SUMO: minutes, from pip's cache);
``make test-all`` runs it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
#: the CPU build of torch the Makefile installs first (a plain requirement would pull a CUDA build)
TORCH_PIN = "torch==2.13.0"

pytestmark = pytest.mark.slow


def _run(cmd: list[str], cwd: Path, timeout_s: float = 1800.0) -> subprocess.CompletedProcess[str]:
    """``cmd`` in ``cwd`` with an environment that cannot see the source tree."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "MAXACCEL_VEHICLE_DIR")}
    out = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout_s, check=False)
    tail = f"{out.stdout[-3000:]}\n{out.stderr[-3000:]}"
    assert out.returncode == 0, f"{' '.join(cmd)} failed ({out.returncode}):\n{tail}"
    return out


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(the fresh venv's bin folder, a working directory outside the source tree) with the wheel installed."""
    root = tmp_path_factory.mktemp("install")
    wheel_dir = root / "wheel"
    build = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-w", str(wheel_dir), str(REPO)], root)
    assert "BuildBackendWarning" not in build.stdout + build.stderr, "the package metadata builds with a deprecation"
    (wheel,) = wheel_dir.glob("maxaccel-*.whl")
    venv = root / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], root)
    pip = str(venv / "bin" / "pip")
    _run([pip, "install", "--quiet", TORCH_PIN], root)
    _run([pip, "install", "--quiet", f"{wheel}[envs,agents,export,sumo]"], root)
    work = root / "work"
    work.mkdir()
    return venv / "bin", work


def test_the_installed_package_is_not_the_source_tree(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    out = _run([str(bin_dir / "python"), "-c", "import dynamics, envs, agents; print(dynamics.__file__)"], work)
    assert str(REPO) not in out.stdout and "site-packages" in out.stdout


def test_simulate_a_preset_from_the_wheel(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    out = _run([str(bin_dir / "maxaccel"), "simulate", "--vehicle", "v1_pc_si", "--json"], work)
    result = json.loads(out.stdout)
    assert result, "simulate printed no result"


def test_every_env_id_makes_from_the_wheel(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    code = ("import gymnasium as gym, envs\n"
            "ids = [i for i in gym.registry if i.startswith('maxaccel/')]\n"
            "assert len(ids) >= 3, ids\n"
            "for i in ids:\n"
            "    env = gym.make(i); env.reset(seed=0); env.step(env.action_space.sample()); env.close()\n"
            "print(len(ids))\n")
    out = _run([str(bin_dir / "python"), "-c", code], work)
    assert int(out.stdout.strip()) >= 3


def test_evaluate_a_shipped_policy_from_the_wheel(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    out = _run([str(bin_dir / "maxaccel"), "evaluate", "--model", "shipped:realistic-ppo", "--episodes", "5",
                "--json"], work)
    assert json.loads(out.stdout)["episodes"] == 5


def test_the_installed_set_imports_without_version_warnings(installed: tuple[Path, Path]) -> None:
    bin_dir, work = installed
    code = "import libsumo, pyarrow, gymnasium, highway_env, stable_baselines3, rliable.library, envs, agents"
    out = _run([str(bin_dir / "python"), "-W", "error::UserWarning", "-c", code], work)
    assert "Warning" not in out.stdout + out.stderr, out.stdout + out.stderr


def test_a_traffic_mix_preset_from_the_wheel(installed: tuple[Path, Path]) -> None:
    """The presets are package data: a preset by name works outside the source tree, in every env."""
    bin_dir, work = installed
    code = ("import gymnasium as gym, envs\n"
            "from dynamics.traffic_mix import traffic_mix\n"
            "assert traffic_mix('norway_all_roads')['N1'] > 0\n"
            "mix = {'preset': 'norway_all_roads', 'as': {'N1': 'V2', 'N3': 'V3', 'M3': None}}\n"
            "ids = [i for i in gym.registry if i.startswith('maxaccel/')]\n"
            "for i in ids:\n"
            "    env = gym.make(i, config={'traffic_mix': mix}); env.reset(seed=0); env.close()\n"
            "print(len(ids))\n")
    out = _run([str(bin_dir / "python"), "-c", code], work)
    assert int(out.stdout.strip()) >= 4
