"""Train a stable-baselines3 agent from a ``configs/train/*.yaml`` file, resumably, saving in the safe format.

Output folder ``runs/<config name>/seed_<S>/``::

    run.json             config, seed, code and library versions, timesteps, wall time, and under
                         ``policy`` the record of policy.pt (agents.safe_format; written last)
    policy.pt            the final policy's state dict (torch.load(weights_only=True))
    checkpoints/         <algo>_<steps>_steps.{json,pt} (+ replay buffer .npz) every N steps and at the end
                         (agents.checkpoints)
    model.zip            SB3's own file of the final model, and vecnormalize.pkl: for SB3 tools only; maxaccel
                         itself loads neither without --allow-pickle
    eval/                EvalCallback: evaluations.npz (incl. success rate), best_model.zip
    monitor/, tb/        Monitor CSVs, TensorBoard logs

``--resume`` continues from the newest checkpoint with the same seed and counts timesteps on: from
the safe files without any opt-in, or from an older run's SB3 checkpoint (zip and pickles) only
with ``allow_pickle``. Every check that can fail (config, output folder, checkpoint files, env
config, action space against the algorithm) runs before anything is written.
"""

from __future__ import annotations

import json
import platform
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from agents.train_config import (
    EVAL_ENV_SEED_OFFSET,
    TrainConfig,
    algo_class,
    check_training_seed,
    evaluation_env_kwargs,
    sub_env_configs,
)
from dynamics.errors import ConfigError
from dynamics.files import check_output_path

REPO = Path(__file__).resolve().parent.parent


def code_version() -> str:
    """``git describe`` of the checkout (``unknown`` outside a git checkout)."""
    try:
        out = subprocess.run(["git", "describe", "--always", "--dirty", "--tags"], cwd=REPO, capture_output=True,
                             text=True, timeout=10, check=True)
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def library_versions() -> dict[str, str]:
    """Versions of the libraries a result depends on."""
    import gymnasium
    import highway_env
    import numpy
    import stable_baselines3
    import torch

    return {"python": platform.python_version(), "numpy": numpy.__version__, "gymnasium": gymnasium.__version__,
            "highway_env": getattr(highway_env, "__version__", "unknown"),
            "stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__}


def make_vec_env(cfg: TrainConfig, seed: int, n_envs: int, env_kwargs: dict[str, Any], vec_env: str,
                 monitor_dir: Path | None, start_steps: int = 0) -> Any:
    """Vectorized, Monitor-wrapped envs: the departure env's batched core (``batched``: one
    :class:`agents.departure_vec.DepartureVecEnv` of ``n_envs`` episodes with light infos, sub-env i seeded
    ``seed + i`` as SB3's ``make_vec_env`` seeds its envs, under a ``VecMonitor``), or SB3's vectorized single
    envs (subprocess workers find our ids through ``envs:<id>``). The batched env's episodes are logged to
    ``<monitor_dir>/batched-from-<start_steps>.monitor.csv``: a resumed run starts a new file (SB3's writer
    would overwrite the file of the same name), so the files of a run, in the order of their start steps,
    hold all its training episodes."""
    from stable_baselines3.common.env_util import make_vec_env as sb3_make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecMonitor

    if vec_env == "batched":
        from agents.departure_vec import DepartureVecEnv

        configs = sub_env_configs(env_kwargs, n_envs)
        env = DepartureVecEnv(n_envs, configs[0], info="light")
        for i, config in enumerate(configs):  # a list of splits: sub-env i runs its own (the rest is shared)
            if config != configs[0]:
                env.env_method("set_conditions", indices=[i], split=config["split"])
        env.seed(seed)
        if monitor_dir is not None:
            monitor_dir.mkdir(parents=True, exist_ok=True)
        return VecMonitor(env, filename=str(monitor_dir / f"batched-from-{start_steps}") if monitor_dir else None,
                          info_keywords=cfg.monitor_keywords)

    cls = SubprocVecEnv if vec_env == "subproc" and n_envs > 1 else DummyVecEnv
    return sb3_make_vec_env(
        cfg.gym_id, n_envs=n_envs, seed=seed, env_kwargs=env_kwargs, vec_env_cls=cls,
        monitor_dir=str(monitor_dir) if monitor_dir else None,
        monitor_kwargs={"info_keywords": cfg.monitor_keywords},
        vec_env_kwargs={"start_method": "spawn"} if cls is SubprocVecEnv else None,
    )


def probe_env(gym_id: str, env_kwargs: dict[str, Any]) -> tuple[Any, Any]:
    """Build and reset one env in this process first, so a bad config is one clear error here rather
    than a crash inside a subprocess worker; returns its observation and action spaces."""
    import gymnasium as gym

    try:
        env = gym.make(gym_id, **env_kwargs)
    except gym.error.Error as err:
        raise ConfigError("env_id", str(err).splitlines()[0]) from None
    try:
        env.reset(seed=0)
        return env.observation_space, env.action_space
    finally:
        env.close()


def check_spaces(cfg: TrainConfig, observation_space: Any, action_space: Any) -> None:
    """The env's spaces suit the algorithm, VecNormalize and the safe policy format."""
    from gymnasium import spaces

    from agents.safe_format import space_to_json

    space_to_json(observation_space, "env observation space")
    space_to_json(action_space, "env action space")
    needs = {"sac": (spaces.Box, "continuous"), "dqn": (spaces.Discrete, "discrete")}.get(cfg.algo)
    if needs is not None and not isinstance(action_space, needs[0]):
        raise ConfigError("algo", f"{cfg.algo} needs {needs[1]} actions, the env's are {action_space} "
                          "(env_kwargs.config.action_type)")
    if cfg.normalize_obs and not isinstance(observation_space, spaces.Box):
        raise ConfigError("normalize.obs", f"VecNormalize needs Box observations, the env's are {observation_space}")


@dataclass(frozen=True)
class TrainResult:
    """Where a run's files went, and how long it took."""

    out_dir: Path
    model_path: Path
    timesteps: int
    wall_s: float


@dataclass(frozen=True, eq=False)
class Start:
    """Where a run starts: from scratch, a safe checkpoint or (opted in) an SB3 checkpoint zip."""

    steps: int
    checkpoint: Any = None  #: agents.checkpoints.Checkpoint
    sb3_zip: Path | None = None


def plan_start(cfg: TrainConfig, ckpt_dir: Path, resume: bool, allow_pickle: bool) -> Start:
    """The newest checkpoint to resume from, its files checked (SB3 ones only with ``allow_pickle``)."""
    from agents.checkpoints import latest_checkpoint, read_checkpoint
    from agents.legacy import opt_in

    found = latest_checkpoint(ckpt_dir, cfg.algo) if resume else None
    if found is None:
        return Start(0)
    if found.record is not None:
        return Start(found.steps, checkpoint=read_checkpoint(found.record))
    assert found.sb3_zip is not None  # latest_checkpoint: no record → an SB3 zip
    opt_in(found.sb3_zip, allow_pickle, " (a checkpoint of an older maxaccel)")
    return Start(found.steps, sb3_zip=found.sb3_zip)


def _vec_envs(cfg: TrainConfig, seed: int, out: Path, start_steps: int = 0) -> tuple[Any, Any]:
    """The training and evaluation envs, VecNormalize-wrapped if the config normalizes."""
    from stable_baselines3.common.vec_env import VecNormalize

    env = make_vec_env(cfg, seed, cfg.n_envs, cfg.env_kwargs, cfg.vec_env, out / "monitor", start_steps)
    eval_kwargs = evaluation_env_kwargs(cfg.env_kwargs, cfg.eval_env_kwargs)
    eval_env = make_vec_env(cfg, seed + EVAL_ENV_SEED_OFFSET, 1, eval_kwargs, "dummy", None)
    if cfg.vec_env == "batched":  # the same wrapper depth as the training env, for EvalCallback's statistics sync
        import warnings

        from stable_baselines3.common.vec_env import VecMonitor

        with warnings.catch_warnings():  # its single env is Monitor-wrapped already; VecMonitor only adds a layer
            warnings.simplefilter("ignore", UserWarning)
            eval_env = VecMonitor(eval_env)
    if cfg.normalize_obs or cfg.normalize_reward:
        # VecNormalize's epsilon floors every entry's variance, so that an entry constant in training
        # cannot saturate on an unseen value (envs.departure.observation.OBS_VARIANCE_FLOOR)
        from envs.departure.observation import OBS_VARIANCE_FLOOR

        env = VecNormalize(env, norm_obs=cfg.normalize_obs, norm_reward=cfg.normalize_reward,
                           epsilon=OBS_VARIANCE_FLOOR)
        eval_env = VecNormalize(eval_env, norm_obs=cfg.normalize_obs, norm_reward=False, training=False,
                                epsilon=OBS_VARIANCE_FLOOR)
    return env, eval_env


def _resume_sb3(cfg: TrainConfig, start: Start, env: Any, seed: int, out: Path, allow_pickle: bool) -> Any:
    """The model of an SB3 checkpoint zip (+ its VecNormalize and replay buffer pickles); opted in."""
    from stable_baselines3.common.buffers import ReplayBuffer
    from stable_baselines3.common.vec_env import VecNormalize

    from agents.legacy import load_sb3_model, load_sb3_normalization, load_sb3_pickle, warn_loaded

    assert start.sb3_zip is not None
    folder = start.sb3_zip.parent
    norm = folder / f"{cfg.algo}_vecnormalize_{start.steps}_steps.pkl"
    if norm.is_file() and isinstance(env, VecNormalize):
        load_sb3_normalization(norm, allow_pickle).apply_to(env, str(norm))
    model = load_sb3_model(algo_class(cfg.algo), start.sb3_zip, allow_pickle, env=env,
                           tensorboard_log=str(out / "tb"), seed=seed)
    buffer = folder / f"{cfg.algo}_replay_buffer_{start.steps}_steps.pkl"
    if buffer.is_file() and hasattr(model, "replay_buffer"):
        loaded = load_sb3_pickle(buffer, allow_pickle)
        if not isinstance(loaded, ReplayBuffer):
            raise ConfigError(str(buffer), "does not hold an SB3 replay buffer")
        model.replay_buffer = loaded
    warn_loaded(start.sb3_zip)
    return model


def build_model(cfg: TrainConfig, env: Any, seed: int, out: Path) -> Any:
    """A new SB3 model of ``cfg`` on ``env`` (hyperparameters already validated)."""
    return algo_class(cfg.algo)(cfg.policy, env, seed=seed, verbose=0, tensorboard_log=str(out / "tb"),
                                **cfg.sb3_hyperparams())


def learn(model: Any, steps: int, callbacks: Any, progress_bar: bool, reset: bool) -> None:
    """``model.learn`` for ``steps`` more timesteps (nothing for 0)."""
    if steps:
        model.learn(total_timesteps=steps, callback=callbacks, progress_bar=progress_bar, reset_num_timesteps=reset,
                    tb_log_name=type(model).__name__.lower())


def _callbacks(cfg: TrainConfig, eval_env: Any, out: Path) -> Any:
    from stable_baselines3.common.callbacks import CallbackList, EvalCallback

    from agents.checkpoints import SafeCheckpointCallback

    per_env = max(1, cfg.n_envs)
    return CallbackList([
        SafeCheckpointCallback(max(cfg.checkpoint_freq_steps // per_env, 1), out / "checkpoints"),
        EvalCallback(eval_env, n_eval_episodes=cfg.eval_episodes, eval_freq=max(cfg.eval_freq_steps // per_env, 1),
                     log_path=str(out / "eval"), best_model_save_path=str(out / "eval"), deterministic=True,
                     verbose=0),
    ])


def _save(model: Any, out: Path) -> dict[str, Any]:
    """The final model: safe policy and checkpoint, and SB3's own files; returns the policy record."""
    from agents.checkpoints import write_checkpoint
    from agents.safe_format import NormalizationStats, write_policy

    vec_normalize = model.get_vec_normalize_env()
    stats = None if vec_normalize is None else NormalizationStats.from_vec_normalize(vec_normalize, "normalize")
    # the final state is also a checkpoint, so a larger budget resumes exactly from here
    write_checkpoint(model, out / "checkpoints")
    record = write_policy(model, out / "policy.pt", stats, "policy")
    model.save(str(out / "model.zip"))
    if vec_normalize is not None:
        vec_normalize.save(str(out / "vecnormalize.pkl"))
    return record.to_json()


def train(cfg: TrainConfig, seed: int | None = None, resume: bool = False, runs_dir: Path = Path("runs"),
          progress_bar: bool = True, allow_pickle: bool = False) -> TrainResult:
    """Train ``cfg`` with ``seed`` (default: the config's), resuming from the newest checkpoint if asked.

    ``allow_pickle`` lets ``resume`` continue from an SB3 checkpoint zip of an older run (it can run code).
    """
    import torch
    from stable_baselines3.common.utils import set_random_seed

    from agents.checkpoints import check_fits, restore_checkpoint

    seed = cfg.seed if seed is None else check_training_seed(seed, "--seed")
    out = runs_dir / cfg.name / f"seed_{seed}"
    check_output_path(out / "run.json", "--runs-dir")
    if (out / "run.json").is_file() and not resume:
        raise ConfigError("--resume", f"{out} already holds a finished run; pass --resume or remove it")
    start = plan_start(cfg, out / "checkpoints", resume, allow_pickle)
    spaces = probe_env(cfg.gym_id, {**cfg.env_kwargs, "config": sub_env_configs(cfg.env_kwargs, 1)[0]})
    check_spaces(cfg, *spaces)
    probe_env(cfg.gym_id, evaluation_env_kwargs(cfg.env_kwargs, cfg.eval_env_kwargs))
    if start.checkpoint is not None:
        check_fits(start.checkpoint, cfg.algo, *spaces, (cfg.normalize_obs, cfg.normalize_reward))
    torch.set_num_threads(1)
    set_random_seed(seed)
    t0 = time.perf_counter()
    env, eval_env = _vec_envs(cfg, seed, out, start.steps)
    if start.sb3_zip is not None:
        model = _resume_sb3(cfg, start, env, seed, out, allow_pickle)
    else:
        model = build_model(cfg, env, seed, out)
        if start.checkpoint is not None:
            restore_checkpoint(model, start.checkpoint)
    (out / "checkpoints").mkdir(parents=True, exist_ok=True)
    learn(model, max(cfg.total_timesteps - start.steps, 0), _callbacks(cfg, eval_env, out), progress_bar,
          reset=start.steps == 0)
    policy = _save(model, out)
    record = {"config": cfg.raw, "config_name": cfg.name, "seed": seed, "algo": cfg.algo, "env_id": cfg.env_id,
              "timesteps": int(model.num_timesteps), "resumed_from_steps": start.steps,
              "wall_s": time.perf_counter() - t0, "code_version": code_version(), "libraries": library_versions(),
              "normalized": cfg.normalize_obs or cfg.normalize_reward, "policy": policy}
    (out / "run.json").write_text(json.dumps(record, indent=2, default=str, allow_nan=False))
    env.close()
    eval_env.close()
    return TrainResult(out, out / "policy.pt", int(model.num_timesteps), time.perf_counter() - t0)
