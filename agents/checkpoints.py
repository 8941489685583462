"""Resumable training checkpoints in the safe format (:mod:`agents.safe_format`): writing, finding, restoring.

Every ``checkpoint_freq_steps`` and at the end of training, ``checkpoints/`` receives

* ``<algo>_<steps>_steps.pt`` — every state dict SB3 itself saves (policy, optimizers) and its torch
  variables (SAC's log entropy coefficient), read back with ``torch.load(weights_only=True)``;
* ``<algo>_replay_buffer_<steps>_steps.npz`` (SAC, DQN) — the filled part of the replay buffer as
  plain arrays, read back with ``allow_pickle=False`` after each array's header is checked;
* ``<algo>_<steps>_steps.json``, written last (a checkpoint without it is incomplete and ignored):
  the policy record with the VecNormalize statistics, SB3's counters (``num_timesteps``,
  ``n_updates``, ``episode_num``, DQN's ``n_calls``) and the replay buffer's name, SHA-256 and position.

Resuming rebuilds the model from the training file (its hyperparameters are the config's, not the
checkpoint's), then loads these. SB3's own checkpoint zips and pickles (``<algo>_<steps>_steps.zip``,
``*_vecnormalize_*.pkl``, ``*_replay_buffer_*.pkl``) of runs trained before this format are resumed
only with ``--allow-pickle`` (:mod:`agents.legacy`).
"""

from __future__ import annotations

import json
import re
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from agents.checks import Flag, Integer, check_keys
from agents.safe_format import (
    NormalizationStats,
    PolicyRecord,
    check_file,
    read_tensors,
    sha256_file,
    write_policy,
)
from dynamics.errors import ConfigError
from dynamics.files import load_json

CHECKPOINT_FORMAT = "maxaccel-checkpoint/1"
#: the replay buffer arrays saved (SB3's ``ReplayBuffer`` without ``optimize_memory_usage``)
BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")
#: engineering bound: a replay buffer file of at most 4 GiB (10⁶ transitions of the departure env are ~0.6 GB)
MAX_BUFFER_BYTES = 4 << 30
_COUNTERS = ("num_timesteps", "n_updates", "episode_num", "n_calls")


@dataclass(frozen=True)
class Found:
    """The newest checkpoint of a run: its step count and its safe record or (older runs) SB3 zip."""

    steps: int
    record: Path | None
    sb3_zip: Path | None


def latest_checkpoint(folder: Path, algo: str) -> Found | None:
    """The newest ``<algo>_<steps>_steps.json`` or ``.zip`` in ``folder`` (the safe one at equal steps)."""
    pattern = re.compile(rf"^{algo}_(\d+)_steps\.(json|zip)$")
    found: dict[int, dict[str, Path]] = {}
    for p in folder.glob(f"{algo}_*_steps.*") if folder.is_dir() else ():
        m = pattern.match(p.name)
        if m:
            found.setdefault(int(m.group(1)), {})[m.group(2)] = p
    if not found:
        return None
    steps = max(found)
    return Found(steps, found[steps].get("json"), None if "json" in found[steps] else found[steps]["zip"])


# ---- writing ------------------------------------------------------------------------------------

def _write_buffer(buffer: Any, path: Path) -> dict[str, Any]:
    """The filled part of ``buffer`` to ``path`` (npz); its JSON entry."""
    n = buffer.buffer_size if buffer.full else buffer.pos
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(tmp, **{name: getattr(buffer, name)[:n] for name in BUFFER_ARRAYS})
    tmp.replace(path)
    return {"file": path.name, "sha256": sha256_file(path), "pos": int(buffer.pos), "full": bool(buffer.full)}


def write_checkpoint(model: Any, folder: Path) -> Path:
    """Write the resumable state of ``model`` to ``folder``; returns the checkpoint's JSON file."""
    algo, steps = type(model).__name__.lower(), int(model.num_timesteps)
    vec_normalize = model.get_vec_normalize_env()
    stats = None if vec_normalize is None else NormalizationStats.from_vec_normalize(vec_normalize, "normalize")
    record = write_policy(model, folder / f"{algo}_{steps}_steps.pt", stats, "checkpoint", full_state=True)
    buffer = getattr(model, "replay_buffer", None)
    data = {
        "format": CHECKPOINT_FORMAT, "policy": record.to_json(),
        "counters": {"num_timesteps": steps, "n_updates": int(model._n_updates), "episode_num": int(model._episode_num),
                     "n_calls": int(getattr(model, "_n_calls", 0))},
        "replay_buffer": None if buffer is None else _write_buffer(
            buffer, folder / f"{algo}_replay_buffer_{steps}_steps.npz"),
    }
    out = folder / f"{algo}_{steps}_steps.json"
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1, allow_nan=False))
    tmp.replace(out)
    return out


class SafeCheckpointCallback(BaseCallback):
    """Every ``save_freq`` calls (vectorized steps), :func:`write_checkpoint` into ``folder``."""

    def __init__(self, save_freq: int, folder: Path) -> None:
        super().__init__()
        self.save_freq = save_freq
        self.folder = folder

    def _on_step(self) -> bool:
        if self.n_calls % self.save_freq == 0:
            write_checkpoint(self.model, self.folder)
        return True


# ---- reading ------------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class Checkpoint:
    """A checked checkpoint: record, counters and replay buffer entry; its files' SHA-256 already verified."""

    path: Path
    record: PolicyRecord
    counters: dict[str, int]
    buffer: dict[str, Any] | None


def read_checkpoint(path: Path, field: str = "--resume") -> Checkpoint:
    """Read and check ``<algo>_<steps>_steps.json`` and the SHA-256 of the files it names."""
    data = check_keys(load_json(path, field), ("format", "policy", "counters", "replay_buffer"), str(path.name))
    if data.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(f"{path.name}.format", f"must be {CHECKPOINT_FORMAT!r}")
    record = PolicyRecord.from_json(data.get("policy"), f"{path.name}.policy")
    check_file(path.parent / record.weights, record.weights_sha256, field)
    counters_in = check_keys(data.get("counters"), _COUNTERS, f"{path.name}.counters")
    counters = {k: Integer(0, 10**12)(counters_in.get(k, 0), f"{path.name}.counters.{k}") for k in _COUNTERS}
    buffer = data.get("replay_buffer")
    if buffer is not None:
        buffer = check_keys(buffer, ("file", "sha256", "pos", "full"), f"{path.name}.replay_buffer")
        name, sha = buffer.get("file"), buffer.get("sha256")
        if not isinstance(name, str) or "/" in name or name.startswith(".") or not isinstance(sha, str):
            raise ConfigError(f"{path.name}.replay_buffer", "must name a file beside the checkpoint and its SHA-256")
        buffer["pos"] = Integer(0, 10**7)(buffer.get("pos"), f"{path.name}.replay_buffer.pos")
        buffer["full"] = Flag()(buffer.get("full"), f"{path.name}.replay_buffer.full")
        check_file(path.parent / name, buffer["sha256"], field, MAX_BUFFER_BYTES)
    return Checkpoint(path, record, counters, buffer)


def _read_array(archive: zipfile.ZipFile, name: str, like: np.ndarray, n: int, field: str) -> np.ndarray:
    """Array ``name`` of an npz, after its header shows ``n`` rows of ``like``'s row shape and dtype."""
    try:
        with archive.open(f"{name}.npy") as fh:
            version = np.lib.format.read_magic(fh)
            if version not in ((1, 0), (2, 0)):
                raise ValueError(f"npy format version {version}")
            read_header = np.lib.format.read_array_header_1_0 if version == (1, 0) else \
                np.lib.format.read_array_header_2_0
            shape, fortran, dtype = read_header(fh)  # the header only, no data yet
            if dtype != like.dtype or tuple(shape) != (n, *like.shape[1:]) or fortran:
                raise ConfigError(field, f"replay buffer array {name} does not fit the model's buffer")
        with archive.open(f"{name}.npy") as fh:
            return np.lib.format.read_array(fh, allow_pickle=False)
    except (KeyError, ValueError, OSError, EOFError, zipfile.BadZipFile) as err:
        raise ConfigError(field, f"replay buffer array {name} is unreadable ({type(err).__name__})") from None


def _restore_buffer(buffer: Any, entry: dict[str, Any], folder: Path, field: str) -> None:
    pos, full = entry["pos"], entry["full"]
    n = buffer.buffer_size if full else pos
    if pos >= buffer.buffer_size:
        raise ConfigError(field, "the checkpoint's replay buffer is larger than hyperparams.buffer_size")
    try:
        archive = zipfile.ZipFile(folder / entry["file"])
    except (OSError, zipfile.BadZipFile) as err:
        raise ConfigError(field, f"{entry['file']} is not an npz file ({type(err).__name__})") from None
    with archive:
        for name in BUFFER_ARRAYS:
            getattr(buffer, name)[:n] = _read_array(archive, name, getattr(buffer, name), n, field)
    buffer.pos, buffer.full = pos, full


def _check_algo_and_spaces(checkpoint: Checkpoint, algo: str, observation_space: Any, action_space: Any,
                           field: str) -> None:
    record = checkpoint.record
    if record.algo != algo or observation_space != record.observation_space or action_space != record.action_space:
        raise ConfigError(field, f"{checkpoint.path.name} was trained with another algorithm or env spaces; "
                          "start a new run")


def check_fits(checkpoint: Checkpoint, algo: str, observation_space: Any, action_space: Any,
               normalize: tuple[bool, bool], field: str = "--resume") -> None:
    """ConfigError unless ``checkpoint`` was written for this algorithm, these env spaces and these
    ``(obs, reward)`` normalize flags (checked before any env or output file is made)."""
    _check_algo_and_spaces(checkpoint, algo, observation_space, action_space, field)
    norm = checkpoint.record.normalization
    flags = (False, False) if norm is None else (norm.norm_obs, norm.norm_reward)
    if flags != normalize:
        raise ConfigError(field, f"{checkpoint.path.name}: its normalize flags differ from the config's; "
                          "start a new run")


def restore_checkpoint(model: Any, checkpoint: Checkpoint, field: str = "--resume") -> int:
    """Load ``checkpoint`` into ``model`` (built from the same config, see :func:`check_fits`); returns its
    step count."""
    import torch

    record = checkpoint.record
    _check_algo_and_spaces(checkpoint, type(model).__name__.lower(), model.observation_space, model.action_space,
                           field)
    state = read_tensors(checkpoint.path.parent / record.weights, record.weights_sha256, field)
    modules, variables = model._get_torch_save_params()
    stored = state.get("pytorch_variables")
    if set(state) != {*modules, "pytorch_variables"} or not isinstance(stored, dict) or set(stored) != set(variables):
        raise ConfigError(field, f"{record.weights} does not hold the state dicts of a {record.algo} model")
    try:
        model.set_parameters({k: state[k] for k in modules}, exact_match=True, device="cpu")
        with torch.no_grad():
            for name in variables:
                getattr(model, name).copy_(stored[name])
    except (RuntimeError, ValueError, TypeError, KeyError) as err:
        raise ConfigError(field, f"{record.weights} does not fit the model: {str(err).splitlines()[0][:160]}") from None
    vec_normalize = model.get_vec_normalize_env()
    if (vec_normalize is None) != (record.normalization is None):
        raise ConfigError(field, f"{checkpoint.path.name}: normalization differs from the config's")
    if vec_normalize is not None and record.normalization is not None:
        record.normalization.apply_to(vec_normalize, field)
    if checkpoint.buffer is not None and getattr(model, "replay_buffer", None) is not None:
        _restore_buffer(model.replay_buffer, checkpoint.buffer, checkpoint.path.parent, field)
    c = checkpoint.counters
    model.num_timesteps, model._n_updates, model._episode_num = c["num_timesteps"], c["n_updates"], c["episode_num"]
    if hasattr(model, "_n_calls"):
        model._n_calls = c["n_calls"]
    return c["num_timesteps"]
