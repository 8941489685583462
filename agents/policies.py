"""Find and load trained policies: a run folder's, or one shipped with the package (``shipped:NAME``).

**Safe format** (what ``maxaccel train`` writes, and all that ships): a run folder's ``run.json``
(config, env id, seed, code and library versions) carries under ``policy`` the record of
``policy.pt`` (:mod:`agents.safe_format`), so loading runs no code. Shipped policies are
``agents/policies/NAME.json`` and ``NAME.pt``; both are listed with their SHA-256 in
``agents/policies/SHA256SUMS`` and checked on every load.

**Legacy**: a run folder of an older maxaccel (``model.zip``, ``vecnormalize.pkl``, a ``run.json``
without ``policy``) or a model ``.zip`` path is an SB3 zip and pickle, loaded only with
``allow_pickle`` (:mod:`agents.legacy`).

Every file is read through ``dynamics.files``; the env id and env kwargs of the metadata pass
:mod:`agents.env_ids` before anything is built.
"""

from __future__ import annotations

import json
import re
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from numpy.typing import NDArray

from agents.checks import Name
from agents.env_ids import check_env_id, check_env_kwargs
from agents.safe_format import NormalizationStats, PolicyRecord, sha256_file
from agents.train_config import evaluation_env_kwargs, split_list
from dynamics.errors import ConfigError
from dynamics.files import load_json, read_text

SHIPPED_DIR = Path(__file__).resolve().parent / "policies"
SHIPPED_PREFIX = "shipped:"
#: ``sha256sum`` format: ``<hex>  <file name>`` per shipped file (``sha256sum -c SHA256SUMS`` checks them too)
SUMS_FILE = "SHA256SUMS"


@dataclass(frozen=True, eq=False)
class PolicyFiles:
    """A resolved policy: its metadata file and contents, and its safe record or legacy SB3 files."""

    name: str
    meta_path: Path
    meta: dict[str, Any]
    env_id: str
    env_kwargs: dict[str, Any]
    record: PolicyRecord | None
    model_zip: Path | None = None
    vecnormalize_pkl: Path | None = None


def shipped_names() -> list[str]:
    """Names usable as ``shipped:NAME``."""
    return sorted(p.stem for p in SHIPPED_DIR.glob("*.pt"))


def recorded_sums(folder: Path | None = None) -> dict[str, str]:
    """File name → SHA-256 from ``SHA256SUMS`` of ``folder`` (default: :data:`SHIPPED_DIR`)."""
    folder = SHIPPED_DIR if folder is None else folder
    sums = {}
    for line in read_text(folder / SUMS_FILE, SUMS_FILE).splitlines():
        digest, _, name = line.partition("  ")
        if name:
            sums[name.strip()] = digest.strip()
    return sums


def verify_shipped(name: str) -> None:
    """``NAME.json`` and ``NAME.pt`` of :data:`SHIPPED_DIR` match their recorded SHA-256; ConfigError otherwise."""
    folder = SHIPPED_DIR
    sums = recorded_sums(folder)
    for file in (f"{name}.json", f"{name}.pt"):
        if sums.get(file) != sha256_file(folder / file):
            raise ConfigError(f"shipped:{name}", f"{folder.name}/{file} does not match its SHA-256 in "
                              f"{folder.name}/{SUMS_FILE} (damaged or altered); reinstall maxaccel")


def _read_meta(path: Path, name: str) -> PolicyFiles:
    """A metadata file (``run.json`` / ``NAME.json``): env id and kwargs checked, record parsed if present.

    The env kwargs are the training env's, or for a run trained on a list of splits (one split per sub-env,
    which a single env cannot run) those of its evaluation env (``eval.env_kwargs`` over them)."""
    meta = load_json(path, "--model")
    if not isinstance(meta, dict) or not isinstance(meta.get("config", {}), dict):
        raise ConfigError(str(path), "must be a run.json object with env_id and config")
    env_id = check_env_id(meta.get("env_id"), f"{path.name}: env_id")
    config = meta.get("config", {})
    env_kwargs = check_env_kwargs(config.get("env_kwargs"), f"{path.name}: config.env_kwargs")
    if split_list(env_kwargs) is not None:  # trained on several splits at once: evaluated as its run evaluated
        ev = config.get("eval", {})
        eval_kwargs = check_env_kwargs(ev.get("env_kwargs") if isinstance(ev, dict) else None,
                                       f"{path.name}: config.eval.env_kwargs")
        env_kwargs = evaluation_env_kwargs(env_kwargs, eval_kwargs)
    record = None if "policy" not in meta else PolicyRecord.from_json(meta["policy"], f"{path.name}: policy")
    return PolicyFiles(name, path, meta, env_id, env_kwargs, record)


def _is(kind: str, path: Path) -> bool:
    """``path.is_dir()`` / ``is_file()``, False for a name the OS refuses (too long, …)."""
    try:
        return path.is_dir() if kind == "dir" else path.is_file()
    except OSError:
        return False


def _legacy(files: PolicyFiles, model_zip: Path) -> PolicyFiles:
    norm = model_zip.with_name("vecnormalize.pkl")
    return PolicyFiles(files.name, files.meta_path, files.meta, files.env_id, files.env_kwargs, None, model_zip,
                       norm if _is("file", norm) else None)


def resolve_policy(spec: str) -> PolicyFiles:
    """``shipped:NAME``, a run folder, its ``run.json`` or a model ``.zip`` → its files."""
    if spec.startswith(SHIPPED_PREFIX):
        name = spec[len(SHIPPED_PREFIX):]
        if name not in shipped_names():
            shipped = ", ".join(shipped_names()) or "none"
            raise ConfigError("--model", f"no shipped policy {name[:60]!r}; shipped: {shipped}")
        verify_shipped(name)
        return _read_meta(SHIPPED_DIR / f"{name}.json", name)
    path = Path(spec)
    if _is("dir", path):
        folder, meta_path, model_zip = path, path / "run.json", None
    elif path.suffix == ".zip" and _is("file", path):
        folder, meta_path, model_zip = path.parent, path.parent / "run.json", path
    elif path.suffix == ".json" and _is("file", path):
        folder, meta_path, model_zip = path.parent, path, None
    else:
        raise ConfigError("--model", f"{spec[:120]!r} is neither shipped:NAME, baseline:NAME, a run folder, "
                          "its run.json nor a model .zip")
    if not _is("file", meta_path):
        raise ConfigError("--model", f"{folder} has no run.json (train with `maxaccel train`)")
    files = _read_meta(meta_path, folder.name)
    if model_zip is not None:
        return _legacy(files, model_zip)
    if files.record is not None:
        return files
    if _is("file", folder / "model.zip"):
        return _legacy(files, folder / "model.zip")
    raise ConfigError("--model", f"{meta_path} holds no policy record and has no model.zip beside it")


class LoadedPolicy:
    """A policy ready to act, an actor of :mod:`agents.evaluate`.

    Its observation statistics are floored at load (:meth:`NormalizationStats.with_variance_floor`
    with :data:`envs.departure.observation.OBS_VARIANCE_FLOOR`): an entry constant in training (a_max
    of a stock-limits run, a flag, a one-hot) has a stored variance ~1e-9, and with SB3's default epsilon
    1e-8 any unseen value of it would hit the clip. Runs of ``maxaccel train`` (epsilon = the floor) are
    unchanged.
    """

    #: acts on a batch of observations (one row each) and keeps no per-episode state
    #: (:func:`agents.evaluate.batchable`)
    batched = True

    def __init__(self, files: PolicyFiles, policy: Any, normalization: NormalizationStats | None,
                 observation_space: Any, action_space: Any) -> None:
        from envs.departure.observation import OBS_VARIANCE_FLOOR

        self.files = files
        self.meta = files.meta
        self.policy = policy  # SB3 policy (safe format) or SB3 model (legacy): both have predict()
        #: the run's frozen VecNormalize statistics, variance floored (None without normalization)
        self.normalization = None if normalization is None else normalization.with_variance_floor(OBS_VARIANCE_FLOOR)
        self.observation_space = observation_space
        self.action_space = action_space

    def normalize(self, obs: NDArray[Any]) -> NDArray[Any]:
        """``obs`` with the training run's frozen VecNormalize statistics, variance floored, applied (unchanged
        without)."""
        return obs if self.normalization is None else self.normalization.normalize(obs)

    def __call__(self, obs: NDArray[Any], info: Mapping[str, Any] | None = None) -> Any:
        """The deterministic action for ``obs`` (``info`` is not read)."""
        action, _ = self.policy.predict(self.normalize(obs), deterministic=True)
        return action

    def check_env(self, env: Any) -> None:
        """ConfigError unless ``env`` has the observation and action spaces the policy was trained on."""
        for what, mine, theirs in (("observation", self.observation_space, env.observation_space),
                                   ("action", self.action_space, env.action_space)):
            if mine != theirs:
                raise ConfigError("--env-config", f"the env's {what} space {theirs} is not the policy's {mine}; "
                                  "evaluate on the env config it was trained for")


def load_policy(spec: str, allow_pickle: bool = False) -> LoadedPolicy:
    """Load ``spec`` (see :func:`resolve_policy`) on the CPU; SB3 zips and pickles only with ``allow_pickle``."""
    from agents.legacy import load_sb3_model, load_sb3_normalization, warn_loaded
    from agents.safe_format import build_policy

    files = resolve_policy(spec)
    if files.record is not None:
        policy = build_policy(files.record, files.meta_path.parent, f"--model {spec[:80]}")
        return LoadedPolicy(files, policy, files.record.normalization, files.record.observation_space,
                            files.record.action_space)
    from agents.train_config import algo_class

    algo = files.meta.get("algo")
    if algo not in ("ppo", "sac", "dqn"):
        raise ConfigError(str(files.meta_path), f"unknown algo {str(algo)[:40]!r}")
    hint = ", or convert it once with agents.legacy.convert_sb3_policy (docs/agents.md)"
    if "policy" in files.meta:
        hint = f", or give the run folder {files.meta_path.parent}, whose safe files need no opt-in"
    assert files.model_zip is not None  # resolve_policy: no record means a model zip
    model = load_sb3_model(algo_class(algo), files.model_zip, allow_pickle, hint, device="cpu")
    stats = None if files.vecnormalize_pkl is None else load_sb3_normalization(files.vecnormalize_pkl, allow_pickle)
    warn_loaded(files.model_zip)
    return LoadedPolicy(files, model, stats, model.observation_space, model.action_space)


def write_sums() -> Path:
    """Rewrite ``SHA256SUMS`` of :data:`SHIPPED_DIR` for every shipped ``NAME.json`` and ``NAME.pt``."""
    folder = SHIPPED_DIR
    lines = [f"{sha256_file(folder / f)}  {f}" for name in sorted(p.stem for p in folder.glob("*.pt"))
             for f in (f"{name}.json", f"{name}.pt")]
    out = folder / SUMS_FILE
    out.write_text("\n".join(lines) + "\n")
    return out


#: ``git describe --always --tags`` of a clean tree: a commit id, or a tag with its distance and commit id
_CLEAN_VERSION = re.compile(r"(?:[0-9A-Za-z._/]+-\d+-g)?[0-9a-f]{7,40}|[0-9A-Za-z._/]+")


def clean_code_version(version: Any) -> bool:
    """Whether ``version`` (a run's ``code_version``) names a clean, committed tree: a string that ``git describe``
    writes for one, not ``unknown`` and without ``dirty`` (any case, any surrounding space)."""
    if not isinstance(version, str) or version != version.strip():
        return False
    return (_CLEAN_VERSION.fullmatch(version) is not None and "dirty" not in version.lower()
            and version.lower() != "unknown")


def ship_policy(run_dir: Path, name: str) -> PolicyFiles:
    """Copy a finished run (``run.json`` with its record, ``policy.pt``) into the package as ``shipped:NAME``; a run
    whose recorded code version is dirty (trained from uncommitted changes) or unknown is refused."""
    Name()(name, "name")
    files = resolve_policy(str(run_dir))
    if files.record is None:
        raise ConfigError("run", f"{run_dir} holds no safe-format policy (policy.pt + its record in run.json)")
    version = files.meta.get("code_version")
    if not clean_code_version(version):
        raise ConfigError("code_version", f"{run_dir} was trained from code version {str(version)[:60]!r}; "
                          "ship only runs trained from a clean, committed tree (a git describe without -dirty)")
    SHIPPED_DIR.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run_dir / files.record.weights, SHIPPED_DIR / f"{name}.pt")
    meta = {**files.meta, "shipped_from": str(run_dir)}
    meta["policy"] = {**meta["policy"], "weights": f"{name}.pt"}
    (SHIPPED_DIR / f"{name}.json").write_text(json.dumps(meta, indent=2, allow_nan=False))
    write_sums()
    return resolve_policy(SHIPPED_PREFIX + name)
