"""Training configuration files (``configs/train/*.yaml``): schema, validation and defaults.

Example::

    env_id: maxaccel/IntersectionDeparture-v0
    env_kwargs: {config: {acceleration_limits: realistic}}
    algo: ppo                      # ppo | sac (continuous actions) | dqn (discrete actions)
    policy: MlpPolicy
    total_timesteps: 200000
    n_envs: 32                     # with vec_env batched: the episodes of the one batched env
    vec_env: batched               # batched (the departure env's default) | subproc | dummy
    normalize: {obs: true, reward: false}
    hyperparams: {learning_rate: 3.0e-4, n_steps: 512, batch_size: 64}
    eval: {freq_steps: 10000, episodes: 20, env_kwargs: {}}
    checkpoint_freq_steps: 20000
    seed: 0
    monitor_keywords: [is_success, crashed, clear_or_elapsed_s, max_decel_imposed_mps2, jerk_rms]

Every key, every hyperparameter of :data:`HYPERPARAMS` and every policy kwarg of
:data:`POLICY_KWARGS` is checked for its type and range before anything is built, so a bad file is
one line naming the field (``hyperparams.batch_size: must be an integer in [2, 65536], got 0``),
never an error from inside stable-baselines3 after the envs have started. ``env_id`` must be an
allowed id (:mod:`agents.env_ids`); hyperparameters that SB3 takes as Python objects (schedules,
classes, action noise, replay buffer classes) cannot be given in a file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.checks import Choice, Flag, Integer, Name, Real, check_keys, check_list
from agents.env_ids import check_env_id, check_env_kwargs
from dynamics.errors import ConfigError
from dynamics.files import load_yaml

ALGOS = ("ppo", "sac", "dqn")
#: ``batched``: the departure env's batched core as one VecEnv (agents.departure_vec; the departure env only,
#: its default); ``subproc`` / ``dummy``: SB3's SubprocVecEnv / DummyVecEnv of single envs
VEC_ENVS = ("batched", "subproc", "dummy")
#: SB3 policy names accepted; the safe policy format rebuilds exactly these (vector observations)
POLICIES = ("MlpPolicy",)
#: info keys the Monitor records by default for the departure env (its episode-end outcome, efficiency and safety)
DEFAULT_MONITOR_KEYWORDS = ("is_success", "crashed", "clear_or_elapsed_s", "max_decel_imposed_mps2", "jerk_rms",
                            "safe_success", "hard_braking_events", "pet_s")
#: the default for the highway-env family, whose info has no departure keys (highway-env's ``crashed``)
HIGHWAY_MONITOR_KEYWORDS = ("crashed",)
_KEYS = (
    "env_id", "env_kwargs", "algo", "policy", "total_timesteps", "n_envs", "vec_env", "normalize",
    "hyperparams", "eval", "checkpoint_freq_steps", "seed", "monitor_keywords", "name",
)
#: engineering bound: 10⁹ steps is more than 2 700 times the shipped 360 000-step budget
TOTAL_TIMESTEPS_MAX = 10**9
#: engineering bound: every SubprocVecEnv worker is a Python process (~150 MB); 64 is far above the
#: cores of any one machine we train on, and the vectorized rollout grows with it
N_ENVS_MAX = 64
#: engineering bound: evaluation episodes per EvalCallback round (20 in the shipped configs)
EVAL_EPISODES_MAX = 10_000
#: engineering bound on n_steps × n_envs of PPO's rollout buffer: 2¹⁷ transitions of the departure
#: env's 75 float32 features are ~40 MB
ROLLOUT_MAX = 2**17
#: activation names of ``policy_kwargs.activation_fn`` → ``torch.nn`` class names
ACTIVATIONS = {"tanh": "Tanh", "relu": "ReLU", "elu": "ELU", "leaky_relu": "LeakyReLU"}
#: engineering bounds of ``net_arch``: 8 hidden layers of ≤ 1024 units (≈ 8 M weights, ~100 MB with
#: Adam's state) are far more than these low-dimensional tasks need; the shipped policies use 64 × 64
NET_LAYERS_MAX, NET_WIDTH_MAX = 8, 1024
#: a run of seed S seeds its training env i with S + i and its evaluation env (EvalCallback) with
#: S + EVAL_ENV_SEED_OFFSET (agents.train); design choice, above any n_envs (N_ENVS_MAX)
EVAL_ENV_SEED_OFFSET = 10_000


@dataclass(frozen=True)
class Nullable:
    """``null`` or a value passing ``check``."""

    check: Any

    def __call__(self, value: Any, field: str) -> Any:
        return None if value is None else self.check(value, field)


@dataclass(frozen=True)
class TrainFreq:
    """Off-policy ``train_freq``: steps between updates, or ``[n, step | episode]``."""

    def __call__(self, value: Any, field: str) -> Any:
        steps = Integer(1, 100_000)
        if isinstance(value, list | tuple):
            if len(value) != 2:
                raise ConfigError(field, f"must be an integer or [n, step|episode], got {value!r}"[:160])
            return [steps(value[0], f"{field}[0]"), Choice(("step", "episode"))(value[1], f"{field}[1]")]
        return steps(value, field)


@dataclass(frozen=True)
class GradientSteps:
    """Off-policy ``gradient_steps``: -1 (as many as environment steps) or 1 … 1000 (engineering bound)."""

    def __call__(self, value: Any, field: str) -> int:
        if value == -1 and not isinstance(value, bool):
            return -1
        return Integer(1, 1000)(value, field)


@dataclass(frozen=True)
class SacEntCoef:
    """SAC ``ent_coef``: a positive number (SB3 asserts > 0), ``auto`` or ``auto_<initial value>``."""

    def __call__(self, value: Any, field: str) -> Any:
        if isinstance(value, str) and value.startswith("auto"):
            initial = value[len("auto_"):] if value.startswith("auto_") else None
            if value == "auto" or (initial and _positive_float(initial)):
                return value
            raise ConfigError(field, f"must be auto, auto_<positive number> or a positive number, got {value!r}"[:160])
        return Real(0.0, 10.0, low_open=True)(value, field)


def _positive_float(text: str) -> bool:
    try:
        number = float(text)
    except ValueError:
        return False
    return math.isfinite(number) and number > 0


@dataclass(frozen=True)
class TargetEntropy:
    """SAC ``target_entropy``: ``auto`` (−dim of the action space) or a number (engineering bound ±1000)."""

    def __call__(self, value: Any, field: str) -> Any:
        return value if value == "auto" else Real(-1000.0, 1000.0)(value, field)


@dataclass(frozen=True)
class NetArch:
    """``net_arch``: a list of layer widths, or (PPO, SAC) a mapping of ``heads`` to such lists."""

    heads: tuple[str, ...]

    def __call__(self, value: Any, field: str) -> Any:
        if isinstance(value, Mapping) and self.heads:
            arch = check_keys(value, self.heads, field)
            return {head: self._layers(layers, f"{field}.{head}") for head, layers in arch.items()}
        return self._layers(value, field)

    @staticmethod
    def _layers(value: Any, field: str) -> list[int]:
        if isinstance(value, list | tuple) and not value:
            return []
        return check_list(value, Integer(1, NET_WIDTH_MAX), field, NET_LAYERS_MAX)


_ACTIVATION = Choice(tuple(ACTIVATIONS))
#: log-std bounds of SB3's SAC actor (stable_baselines3/sac/policies.py LOG_STD_MIN, LOG_STD_MAX)
_LOG_STD = Real(-20.0, 2.0)
#: accepted ``policy_kwargs`` per algorithm (the constructor arguments of SB3's MlpPolicy of each)
POLICY_KWARGS: dict[str, dict[str, Any]] = {
    "ppo": {"net_arch": NetArch(("pi", "vf")), "activation_fn": _ACTIVATION, "ortho_init": Flag(),
            "log_std_init": _LOG_STD, "share_features_extractor": Flag()},
    "sac": {"net_arch": NetArch(("pi", "qf")), "activation_fn": _ACTIVATION, "log_std_init": _LOG_STD,
            "n_critics": Integer(1, 10), "share_features_extractor": Flag()},
    "dqn": {"net_arch": NetArch(()), "activation_fn": _ACTIVATION},
}


@dataclass(frozen=True)
class PolicyKwargs:
    """``policy_kwargs`` of ``algo`` (see :data:`POLICY_KWARGS`), in their JSON form."""

    algo: str

    def __call__(self, value: Any, field: str) -> dict[str, Any]:
        table = POLICY_KWARGS[self.algo]
        data = check_keys(value, table, field)
        return {key: table[key](v, f"{field}.{key}") for key, v in data.items()}


# Ranges: γ ∈ [0, 1] and λ ∈ [0, 1] by definition (Sutton & Barto 2018, §3.3; Schulman et al. 2016,
# GAE); PPO's clip ε ∈ (0, 1] (Schulman et al. 2017, Eq. 7: the ratio is clipped to [1 − ε, 1 + ε]);
# τ ∈ (0, 1] (Polyak averaging, Lillicrap et al. 2016; 1 = hard copy); ε-greedy rates are
# probabilities (Mnih et al. 2015). Every other upper bound is an engineering bound stated here:
# learning rate ≤ 1 (Adam diverges long before), loss weights ≤ 10, gradient norm ≤ 1000, epochs
# ≤ 100, batch ≤ 2¹⁶, replay buffer ≤ 10⁶ (SB3's default; 0.6 GB of the departure env's observations
# and next observations), intervals ≤ 10⁷ steps.
_LR = Real(0.0, 1.0, low_open=True)
_GAMMA = Real(0.0, 1.0)
_TAU = Real(0.0, 1.0, low_open=True)
_PROB = Real(0.0, 1.0)
_CLIP = Real(0.0, 1.0, low_open=True)
_GRAD = Real(0.0, 1000.0, low_open=True)
_WINDOW = Integer(1, 100_000)
_SDE_FREQ = Integer(-1, 2**16)
_OFF_POLICY = {
    "learning_rate": _LR, "buffer_size": Integer(1, 10**6), "learning_starts": Integer(0, TOTAL_TIMESTEPS_MAX),
    "batch_size": Integer(1, 2**16), "tau": _TAU, "gamma": _GAMMA, "train_freq": TrainFreq(),
    "gradient_steps": GradientSteps(), "target_update_interval": Integer(1, 10**7), "stats_window_size": _WINDOW,
}
#: accepted hyperparameters per algorithm (SB3's constructor arguments that a file can give)
HYPERPARAMS: dict[str, dict[str, Any]] = {
    "ppo": {
        "learning_rate": _LR, "n_steps": Integer(1, ROLLOUT_MAX), "batch_size": Integer(2, 2**16),
        "n_epochs": Integer(1, 100), "gamma": _GAMMA, "gae_lambda": Real(0.0, 1.0), "clip_range": _CLIP,
        "clip_range_vf": Nullable(_CLIP), "normalize_advantage": Flag(), "ent_coef": Real(0.0, 1.0),
        "vf_coef": Real(0.0, 10.0), "max_grad_norm": _GRAD, "use_sde": Flag(), "sde_sample_freq": _SDE_FREQ,
        "target_kl": Nullable(Real(0.0, 1.0, low_open=True)), "stats_window_size": _WINDOW,
        "policy_kwargs": PolicyKwargs("ppo"),
    },
    "sac": {
        **_OFF_POLICY, "ent_coef": SacEntCoef(), "target_entropy": TargetEntropy(), "use_sde": Flag(),
        "sde_sample_freq": _SDE_FREQ, "use_sde_at_warmup": Flag(), "policy_kwargs": PolicyKwargs("sac"),
    },
    "dqn": {
        **_OFF_POLICY, "exploration_fraction": _PROB, "exploration_initial_eps": _PROB,
        "exploration_final_eps": _PROB, "max_grad_norm": _GRAD, "policy_kwargs": PolicyKwargs("dqn"),
    },
}


def algo_class(name: str) -> Any:
    """The SB3 class of ``ppo``, ``sac`` or ``dqn``."""
    from stable_baselines3 import DQN, PPO, SAC

    return {"ppo": PPO, "sac": SAC, "dqn": DQN}[name]


def sb3_policy_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """JSON-form policy kwargs → SB3's: ``activation_fn`` name → its ``torch.nn`` class."""
    out = dict(kwargs)
    if "activation_fn" in out:
        import torch

        out["activation_fn"] = getattr(torch.nn, ACTIVATIONS[out["activation_fn"]])
    return out


def json_policy_kwargs(kwargs: Mapping[str, Any], algo: str, field: str) -> dict[str, Any]:
    """SB3 policy kwargs → their JSON form (ConfigError for anything :data:`POLICY_KWARGS` cannot express)."""
    out = dict(kwargs)
    if "activation_fn" in out:
        by_class = {cls: name for name, cls in ACTIVATIONS.items()}
        cls_name = getattr(out["activation_fn"], "__name__", None)
        if cls_name not in by_class:
            raise ConfigError(field, f"activation_fn {cls_name!r} has no name in the safe format")
        out["activation_fn"] = by_class[cls_name]
    return PolicyKwargs(algo)(out, field)


@dataclass(frozen=True)
class TrainConfig:
    """A validated training configuration (see the module docstring for the file form)."""

    name: str
    env_id: str
    env_kwargs: dict[str, Any]
    algo: str
    policy: str
    total_timesteps: int
    n_envs: int
    vec_env: str
    normalize_obs: bool
    normalize_reward: bool
    hyperparams: dict[str, Any]
    eval_freq_steps: int
    eval_episodes: int
    eval_env_kwargs: dict[str, Any]
    checkpoint_freq_steps: int
    seed: int
    monitor_keywords: tuple[str, ...]
    raw: dict[str, Any] = field(default_factory=dict, compare=False)

    @property
    def gym_id(self) -> str:
        """The ``envs:<id>`` form: subprocess workers import ``envs`` (our ids and highway-env's) first."""
        return f"envs:{self.env_id}"

    def sb3_hyperparams(self) -> dict[str, Any]:
        """The hyperparameters as SB3's constructor takes them (activation class, ``train_freq`` tuple)."""
        out = dict(self.hyperparams)
        if "policy_kwargs" in out:
            out["policy_kwargs"] = sb3_policy_kwargs(out["policy_kwargs"])
        if isinstance(out.get("train_freq"), list):
            out["train_freq"] = tuple(out["train_freq"])
        return out


def check_training_seed(value: Any, field: str) -> int:
    """A training seed: every env seed of its run (up to seed + :data:`EVAL_ENV_SEED_OFFSET`) in the training
    seed space of :mod:`envs.departure.splits`, never in the benchmark's evaluation seed space."""
    from envs.departure.splits import EVALUATION_SEEDS, TRAINING_SEEDS

    top = TRAINING_SEEDS.stop - 1 - EVAL_ENV_SEED_OFFSET
    is_int = isinstance(value, int) and not isinstance(value, bool)
    if is_int and top < value < EVALUATION_SEEDS.stop:
        where = "is in" if value in EVALUATION_SEEDS else f"gives env seeds up to {value + EVAL_ENV_SEED_OFFSET} in"
        raise ConfigError(field, f"{value} {where} the evaluation seed space [{EVALUATION_SEEDS.start}, "
                          f"{EVALUATION_SEEDS.stop}) of the benchmark splits (envs.departure.splits); a training "
                          f"seed is at most {top}")
    return Integer(0, top)(value, field)


def check_hyperparams(algo: str, value: Any, n_envs: int) -> dict[str, Any]:
    """``hyperparams`` of ``algo``: every key known, every value in range, cross-field rules of SB3."""
    table = HYPERPARAMS[algo]
    data = check_keys(value if value is not None else {}, table, "hyperparams")
    out = {key: table[key](v, f"hyperparams.{key}") for key, v in data.items()}
    if algo == "ppo" and out.get("n_steps", 2048) * n_envs > ROLLOUT_MAX:
        raise ConfigError("hyperparams.n_steps", f"n_steps × n_envs must be ≤ {ROLLOUT_MAX}")
    if algo == "ppo" and out.get("n_steps", 2048) * n_envs < 2:
        raise ConfigError("hyperparams.n_steps", "n_steps × n_envs must be ≥ 2 (advantage normalization)")
    if isinstance(out.get("train_freq"), list) and out["train_freq"][1] == "episode" and n_envs > 1:
        raise ConfigError("hyperparams.train_freq", "episodic train_freq needs n_envs: 1")
    return out


def _monitor_keywords(value: Any, env_id: str) -> tuple[str, ...]:
    """``monitor_keywords``: info keys the Monitor records at episode ends (identifiers, ≤ 32); by default
    those of ``env_id``'s info."""
    if value is None:
        return DEFAULT_MONITOR_KEYWORDS if env_id.endswith("IntersectionDeparture-v0") else HIGHWAY_MONITOR_KEYWORDS
    if isinstance(value, list | tuple) and not value:
        return ()
    return tuple(check_list(value, _identifier, "monitor_keywords", 32))


def _identifier(value: Any, field: str) -> str:
    if isinstance(value, str) and value.isidentifier() and len(value) <= 64:
        return value
    raise ConfigError(field, f"must be an info key (an identifier of ≤ 64 characters), got {value!r}"[:160])


def _vec_env(value: Any, env_id: str) -> str:
    """``vec_env``: one of :data:`VEC_ENVS`; ``batched`` (the default for the departure env) only for the departure
    env, whose batched core it is; ``subproc`` the default for the others."""
    from agents.baselines import ENV_ID

    if value is None:
        return "batched" if env_id == ENV_ID else "subproc"
    choice = Choice(VEC_ENVS)(value, "vec_env")
    if choice == "batched" and env_id != ENV_ID:
        raise ConfigError("vec_env", f"batched is the batched core of {ENV_ID}; use subproc or dummy for {env_id}")
    return choice


def split_list(env_kwargs: dict[str, Any]) -> list[str] | None:
    """The official splits of a training config that trains on several (``env_kwargs.config.split`` a list), else
    None: with ``vec_env: batched`` sub-env i runs split ``splits[i % len(splits)]`` (equal shares of the batch)."""
    split = (env_kwargs.get("config") or {}).get("split")
    return list(split) if isinstance(split, list) else None


def evaluation_env_kwargs(env_kwargs: dict[str, Any], eval_env_kwargs: dict[str, Any]) -> dict[str, Any]:
    """The env kwargs of a training run's evaluation env: the training kwargs with ``eval.env_kwargs`` over them,
    key by key at the top level; a given ``config`` replaces the training one but for the keys of the policy's
    interface (:data:`envs.departure.splits.POLICY_KEYS`: action and observation), which it inherits unless it
    names them, so the evaluation env has the spaces the policy is trained on."""
    from envs.departure.splits import policy_interface

    out = {**env_kwargs, **eval_env_kwargs}
    if "config" in eval_env_kwargs:
        out["config"] = {**policy_interface(env_kwargs.get("config") or {}), **(eval_env_kwargs["config"] or {})}
    return out


def sub_env_configs(env_kwargs: dict[str, Any], n_envs: int) -> list[dict[str, Any]]:
    """The env config of each of ``n_envs`` sub-envs: all the same, or with a :func:`split_list` one split each."""
    config = dict(env_kwargs.get("config") or {})
    splits = split_list(env_kwargs)
    if splits is None:
        return [config] * n_envs
    return [{**config, "split": splits[i % len(splits)]} for i in range(n_envs)]


def _check_split_list(cfg: TrainConfig) -> None:
    """A list of splits: official split names, each once, with the batched env, n_envs a multiple of their number
    and an explicit evaluation env config (a single env runs one split)."""
    from envs.departure.splits import SPLITS

    splits = split_list(cfg.env_kwargs)
    if splits is None:
        return
    field = "env_kwargs.config.split"
    if not splits or len(set(map(str, splits))) < len(splits) or any(s not in SPLITS for s in splits):
        names = ", ".join(SPLITS)
        raise ConfigError(field, f"a list must name official splits ({names}) each once, got {splits}"[:160])
    if cfg.vec_env != "batched" or cfg.n_envs % len(splits):
        raise ConfigError(field, f"a list of {len(splits)} splits needs vec_env batched and n_envs a multiple of "
                          f"{len(splits)} (sub-env i runs split i mod {len(splits)}), got {cfg.vec_env}, {cfg.n_envs}")
    if "config" not in cfg.eval_env_kwargs:
        raise ConfigError("eval.env_kwargs", f"with a list of splits in {field}, give the evaluation env's config "
                          "(e.g. {config: {split: hard}}): a single env runs one split")


def _normalize(value: Any) -> tuple[bool, bool]:
    """``normalize``: ``{obs: bool, reward: bool}``."""
    data = check_keys(value if value is not None else {}, ("obs", "reward"), "normalize")
    return (Flag()(data.get("obs", False), "normalize.obs"), Flag()(data.get("reward", False), "normalize.reward"))


def config_from_dict(data: Any, name: str = "train") -> TrainConfig:
    """Validate a parsed training configuration; every problem is a one-line ConfigError."""
    if not isinstance(data, dict):
        raise ConfigError("config", "must be a YAML mapping")
    data = check_keys(data, _KEYS, "")
    if "env_id" not in data:
        raise ConfigError("env_id", "missing (e.g. maxaccel/IntersectionDeparture-v0)")
    algo = Choice(ALGOS)(data.get("algo", "ppo"), "algo")
    n_envs = Integer(1, N_ENVS_MAX)(data.get("n_envs", 2), "n_envs")
    total = Integer(1, TOTAL_TIMESTEPS_MAX)(data.get("total_timesteps", 100_000), "total_timesteps")
    ev = check_keys(data.get("eval") if data.get("eval") is not None else {}, ("freq_steps", "episodes", "env_kwargs"),
                    "eval")
    normalize_obs, normalize_reward = _normalize(data.get("normalize"))
    steps = Integer(1, TOTAL_TIMESTEPS_MAX)
    cfg = TrainConfig(
        name=Name()(data.get("name", name), "name" if "name" in data else "name (default: the file name)"),
        env_id=check_env_id(data["env_id"], "env_id"),
        env_kwargs=check_env_kwargs(data.get("env_kwargs"), "env_kwargs"),
        algo=algo,
        policy=Choice(POLICIES)(data.get("policy", "MlpPolicy"), "policy"),
        total_timesteps=total,
        n_envs=n_envs,
        vec_env=_vec_env(data.get("vec_env"), check_env_id(data["env_id"], "env_id")),
        normalize_obs=normalize_obs,
        normalize_reward=normalize_reward,
        hyperparams=check_hyperparams(algo, data.get("hyperparams"), n_envs),
        eval_freq_steps=steps(ev.get("freq_steps", max(total // 10, 1)), "eval.freq_steps"),
        eval_episodes=Integer(1, EVAL_EPISODES_MAX)(ev.get("episodes", 20), "eval.episodes"),
        eval_env_kwargs=check_env_kwargs(ev.get("env_kwargs"), "eval.env_kwargs"),
        checkpoint_freq_steps=steps(data.get("checkpoint_freq_steps", max(total // 10, 1)), "checkpoint_freq_steps"),
        seed=check_training_seed(data.get("seed", 0), "seed"),
        monitor_keywords=_monitor_keywords(data.get("monitor_keywords"), check_env_id(data["env_id"], "env_id")),
        raw=dict(data),
    )
    _check_split_list(cfg)
    if cfg.vec_env == "batched" and "render_mode" in cfg.env_kwargs:
        raise ConfigError("env_kwargs.render_mode", "the batched env does not render; use vec_env dummy to render")
    try:
        json.dumps(data, default=str, allow_nan=False)  # run.json records the config as given
    except ValueError:
        raise ConfigError("config", "holds NaN or infinity (e.g. in env_kwargs.config); give finite numbers") from None
    return cfg


def load_train_config(path: str | Path) -> TrainConfig:
    """Read (``dynamics.files``: UTF-8, safe YAML, no duplicate keys, bounded nesting) and validate a training file."""
    p = Path(path)
    data = load_yaml(p, "--config")
    return config_from_dict(data, name=p.stem)
