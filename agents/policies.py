"""Find and load trained policies: a run folder's model, or a policy shipped with the package.

A policy is a stable-baselines3 ``.zip`` with a ``run.json`` beside it (written by
:func:`agents.train.train`: algorithm, env id, training env kwargs, seed, code version) and, if the
run normalized observations, a ``vecnormalize.pkl``. Shipped policies live in ``agents/policies/``
as ``NAME.zip``, ``NAME.json`` and ``NAME.vecnormalize.pkl`` and are addressed as ``shipped:NAME``.
"""

from __future__ import annotations

import json
import pickle
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError

SHIPPED_DIR = Path(__file__).resolve().parent / "policies"
SHIPPED_PREFIX = "shipped:"


@dataclass(frozen=True)
class PolicyFiles:
    """Where a policy's model, metadata and normalization statistics are."""

    name: str
    model: Path
    meta: Path
    vecnormalize: Path | None


def shipped_names() -> list[str]:
    """Names usable as ``shipped:NAME``."""
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.zip"))


def resolve_policy(spec: str) -> PolicyFiles:
    """``shipped:NAME``, a run folder, or a model ``.zip`` path → its files."""
    if spec.startswith(SHIPPED_PREFIX):
        name = spec[len(SHIPPED_PREFIX):]
        model = SHIPPED_DIR / f"{name}.zip"
        if not model.is_file():
            raise ConfigError("--model", f"no shipped policy {name!r}; shipped: {', '.join(shipped_names()) or 'none'}")
        norm = SHIPPED_DIR / f"{name}.vecnormalize.pkl"
        return PolicyFiles(name, model, SHIPPED_DIR / f"{name}.json", norm if norm.is_file() else None)
    path = Path(spec)
    if path.is_dir():
        path = path / "model.zip"
    if not path.is_file():
        raise ConfigError("--model", f"{spec!r} is neither shipped:NAME, a run folder nor a model file")
    meta = path.with_name("run.json")
    if not meta.is_file():
        raise ConfigError("--model", f"{path} has no run.json beside it (train with `maxaccel train`)")
    norm = path.with_name("vecnormalize.pkl")
    return PolicyFiles(path.parent.name, path, meta, norm if norm.is_file() else None)


class ObservationNormalizer:
    """The frozen observation normalization of a VecNormalize run (identity without one)."""

    def __init__(self, path: Path | None) -> None:
        self.stats: Any = None
        if path is not None:
            with path.open("rb") as fh:
                vec_normalize = pickle.load(fh)  # noqa: S301 - our own training artefact
            self.stats = vec_normalize

    def __call__(self, obs: NDArray[Any]) -> NDArray[Any]:
        if self.stats is None or not getattr(self.stats, "norm_obs", False):
            return obs
        rms = self.stats.obs_rms
        clip = self.stats.clip_obs
        return np.clip((obs - rms.mean) / np.sqrt(rms.var + self.stats.epsilon), -clip, clip).astype(np.float32)


@dataclass
class LoadedPolicy:
    """A policy ready to act, an actor of :mod:`agents.evaluate`: model, metadata and observation normalizer."""

    files: PolicyFiles
    meta: dict[str, Any]
    model: Any
    normalize: ObservationNormalizer

    def __call__(self, obs: NDArray[Any], info: Mapping[str, Any] | None = None) -> Any:
        """The deterministic action for ``obs`` (``info`` is not read)."""
        action, _ = self.model.predict(self.normalize(obs), deterministic=True)
        return action


def load_policy(spec: str) -> LoadedPolicy:
    """Load ``spec`` (see :func:`resolve_policy`) on the CPU."""
    from agents.train import algo_class

    files = resolve_policy(spec)
    meta = json.loads(files.meta.read_text())
    algo = meta.get("algo")
    if algo not in ("ppo", "sac", "dqn"):
        raise ConfigError(str(files.meta), f"unknown algo {algo!r}")
    model = algo_class(algo).load(str(files.model), device="cpu")
    return LoadedPolicy(files, meta, model, ObservationNormalizer(files.vecnormalize))


def ship_policy(run_dir: Path, name: str) -> PolicyFiles:
    """Copy a finished run (model, run.json, VecNormalize statistics) into the package as ``shipped:NAME``."""
    import shutil

    model = run_dir / "model.zip"
    meta = run_dir / "run.json"
    if not model.is_file() or not meta.is_file():
        raise ConfigError("run", f"{run_dir} holds no finished run (model.zip + run.json)")
    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model, SHIPPED_DIR / f"{name}.zip")
    record = json.loads(meta.read_text())
    record["shipped_from"] = str(run_dir)
    (SHIPPED_DIR / f"{name}.json").write_text(json.dumps(record, indent=2, default=str))
    norm = run_dir / "vecnormalize.pkl"
    if norm.is_file():
        shutil.copyfile(norm, SHIPPED_DIR / f"{name}.vecnormalize.pkl")
    return resolve_policy(SHIPPED_PREFIX + name)
