"""stable-baselines3 zips and pickles: loaded only when the caller opts in, and converted once.

An SB3 ``model.zip`` keeps its spaces, schedules and classes as cloudpickle blobs (the
``:serialized:`` fields of its ``data`` member), and ``vecnormalize.pkl`` and SB3's replay buffers
are pickles: loading any of them runs whatever code the file's author put in. maxaccel's own files
are in the safe format (:mod:`agents.safe_format`); a zip or pickle is read only with
``--allow-pickle`` (Python: ``allow_pickle=True``), which warns once per process, after the first
such file has loaded (:class:`PickleWarning`). Without it, loading stops with one line that says how to opt in.
:func:`convert_sb3_policy` turns a trusted SB3 model (and its VecNormalize pickle) into the safe format.
"""

from __future__ import annotations

import json
import pickle
import warnings
from pathlib import Path
from typing import Any

from dynamics.errors import ConfigError
from dynamics.files import load_json

_warned = False


class PickleWarning(UserWarning):
    """A stable-baselines3 zip or pickle is being loaded: it can run code."""


def opt_in(path: Path, allow_pickle: bool, hint: str = "") -> None:
    """Refuse to load the zip or pickle ``path`` unless ``allow_pickle``."""
    if not allow_pickle:
        raise ConfigError(str(path), "stable-baselines3 zips and pickles can run code when loaded; load it only if "
                          f"you trust it, with --allow-pickle (Python: allow_pickle=True){hint}")


def warn_loaded(path: Path) -> None:
    """The process's one :class:`PickleWarning`; callers emit it once everything they opted into has loaded
    (a file that fails to load is one error line instead)."""
    global _warned
    if not _warned:
        _warned = True
        warnings.warn(f"loaded {path} with --allow-pickle: SB3 zips and pickles can run code; use only trusted ones",
                      PickleWarning, stacklevel=2)


def _problem(err: BaseException) -> str:
    text = str(err).strip()
    return f"{type(err).__name__}: {text.splitlines()[0][:160]}" if text else type(err).__name__


def load_sb3_model(cls: Any, path: Path, allow_pickle: bool, hint: str = "", **kwargs: Any) -> Any:
    """``cls.load(path, **kwargs)`` after :func:`opt_in`; a damaged file is one ConfigError."""
    opt_in(path, allow_pickle, hint)
    try:
        model = cls.load(str(path), **kwargs)
    except Exception as err:  # noqa: BLE001 - unpickling arbitrary bytes can raise any exception type
        raise ConfigError(str(path), f"not a loadable stable-baselines3 model ({_problem(err)})") from None
    return model


def load_sb3_pickle(path: Path, allow_pickle: bool, hint: str = "") -> Any:
    """``pickle.load`` of ``path`` after :func:`opt_in`; a damaged file is one ConfigError."""
    opt_in(path, allow_pickle, hint)
    try:
        with path.open("rb") as fh:
            obj = pickle.load(fh)  # noqa: S301 - the caller opted in
    except Exception as err:  # noqa: BLE001 - unpickling arbitrary bytes can raise any exception type
        raise ConfigError(str(path), f"not a readable pickle ({_problem(err)})") from None
    return obj


def load_sb3_normalization(path: Path, allow_pickle: bool, hint: str = "") -> Any:
    """The :class:`~agents.safe_format.NormalizationStats` of a ``vecnormalize.pkl``."""
    from agents.safe_format import NormalizationStats

    vec = load_sb3_pickle(path, allow_pickle, hint)
    try:
        return NormalizationStats.from_vec_normalize(vec, str(path))
    except AttributeError:
        raise ConfigError(str(path), "does not hold VecNormalize statistics") from None


def convert_sb3_policy(model_zip: Path, meta_json: Path, vecnormalize_pkl: Path | None, weights: Path, *,
                       allow_pickle: bool) -> dict[str, Any]:
    """Convert a trusted SB3 model (+ VecNormalize pickle) into the safe format; returns the new metadata.

    Writes the policy's state dict to ``weights`` and adds its record (key ``policy``) to
    ``meta_json`` (a run's ``run.json`` or a shipped ``NAME.json``). For a legacy run folder::

        convert_sb3_policy(run / "model.zip", run / "run.json", run / "vecnormalize.pkl", run / "policy.pt",
                           allow_pickle=True)

    after which ``maxaccel evaluate --model RUN`` needs no ``--allow-pickle``. This unpickles both
    files, so ``allow_pickle`` must be true: convert only files you trust.
    """
    from agents.safe_format import write_policy
    from agents.train_config import algo_class

    meta = load_json(meta_json, "meta")
    if not isinstance(meta, dict) or meta.get("algo") not in ("ppo", "sac", "dqn"):
        raise ConfigError(str(meta_json), "must be a run.json with algo ppo, sac or dqn")
    if weights.parent != meta_json.parent:
        raise ConfigError(str(weights), "must be beside the metadata file")
    model = load_sb3_model(algo_class(meta["algo"]), model_zip, allow_pickle, device="cpu")
    stats = None if vecnormalize_pkl is None else load_sb3_normalization(vecnormalize_pkl, allow_pickle)
    warn_loaded(model_zip)
    meta["policy"] = write_policy(model, weights, stats, str(model_zip)).to_json()
    meta_json.write_text(json.dumps(meta, indent=2, allow_nan=False))
    return meta
