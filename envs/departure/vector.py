"""``DepartureVectorEnv``: many ``maxaccel/IntersectionDeparture-v0`` episodes as one Gymnasium ``VectorEnv``.

The vector env runs ``num_envs`` sub-environments in one batched core (:class:`envs.departure.core.DepartureCore`),
the same code as the single env, so sub-env i behaves exactly as ``gym.make("maxaccel/IntersectionDeparture-v0")``
given the same config, seeds and actions.

* **Config**: one config dict (the single env's keys, :data:`envs.departure.config.DEFAULT_CONFIG`) for every
  sub-env; :meth:`DepartureVectorEnv.set_conditions` changes keys of some or all of them between episodes,
  as the single env's ``set_conditions`` does (the spaces' keys excepted: the spaces are fixed at construction, with
  any ``observation`` and ``action`` type of the single env, e.g. highway-env's ``Kinematics`` and
  ``DiscreteMetaAction``, giving each sub-env the single env's observations). ``get_attr("config")`` returns
  copies: a sub-env's config changes through ``set_conditions`` only, validated at once, so a bad key can never
  surface inside ``step``'s auto-reset.
* **Seeds**: ``reset(seed=s)`` resets sub-env i with episode seed s + i (a list gives each its own; None
  draws), and seeds its stream of training episode seeds as the single env's ``reset(seed=s + i)`` does;
  every later episode of sub-env i (an auto-reset, or ``reset()`` without a seed) takes the next seed of
  that stream. A sub-env's trajectory does not depend on the batch size or on its neighbours.
  ``reset(seed=[...], options={"reset_mask": mask})`` resets only the masked sub-envs (Gymnasium's idiom;
  the batched evaluation runs each seeded episode this way, ``agents.evaluate.run_episodes_batched``).
* **Auto-reset**: ``gymnasium.vector.AutoresetMode.SAME_STEP`` (the SB3 convention): the step that ends
  an episode (terminated or truncated) resets that sub-env at once and returns the new episode's first
  observation; the last observation is ``infos["final_obs"][i]`` and the last step's info
  ``infos["final_info"]`` (arrays over all sub-envs, masks ``infos["_final_obs"]``, ``final_info["_key"]``),
  and the sub-env's top-level info entries are those of the new episode's reset (with ``episode_seed``).
* **Infos** (``info="full"``, the default): Gymnasium vector dicts, each key of the single env's info an
  array over the sub-envs with its mask ``"_key"``: flags as bool, counts as int64, numbers as float64,
  per-lane pairs (``lag_s``, ...) as (num_envs, 2) arrays, strings as object arrays; ``episode_seed`` only for
  the sub-envs just reset. ``info="light"`` (for training speed): no per-step entries; only, for the sub-envs
  whose episode ended, ``final_obs`` and ``final_info`` with the episode's outcome
  (:data:`envs.departure.core.EPISODE_FIELDS`: what Monitor wrappers and the evaluation read at an episode's end).

``agents.departure_vec.DepartureVecEnv`` wraps it as a stable-baselines3 ``VecEnv``.
"""

from __future__ import annotations

import copy
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from envs.action_check import ActionError, check_action
from envs.checks import choice, integer, show
from envs.departure.conditions import Conditions
from envs.departure.core import EPISODE_FIELDS, DepartureCore

#: values of ``info``: every info entry per step, or only the episode outcomes at the end (module docstring)
INFO_MODES = ("full", "light")
#: the largest accepted ``num_envs``: engineering bound (a batch of 4096 episodes holds ~100 MB of arrays)
MAX_NUM_ENVS = 4096
#: the attributes :meth:`DepartureVectorEnv.get_attr` reads per sub-env
ATTRIBUTES = ("acceleration_limits", "traffic_acceleration_limits", "acceleration_model", "config", "episode_seed")


class DepartureVectorEnv(VectorEnv):  # type: ignore[misc]
    """``num_envs`` departure episodes stepped at once (module docstring)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 16, config: dict[str, Any] | None = None, info: str = "full") -> None:
        self.num_envs = integer("num_envs", num_envs, 1, MAX_NUM_ENVS)
        self.info_mode = choice("info", info, INFO_MODES)
        base = Conditions(config)
        #: per sub-env: its config between episodes (sharing the first's registry until one changes it)
        self._conditions = [base] + [base.copy() for _ in range(self.num_envs - 1)]
        st = base.settings
        #: the action of every sub-env (its keys fix the spaces, so they are the same for all)
        self._action = st.action
        self._core = DepartureCore(self.num_envs, st.features, st.vehicles_per_lane, st.kinematics)
        self.single_observation_space = self._core.observation_space()
        self.single_action_space: spaces.Space[Any] = st.action.space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._started = False
        self._episode_seeds = np.zeros(self.num_envs, dtype=np.int64)
        self._all_true = np.ones(self.num_envs, dtype=bool)
        self._all_true.setflags(write=False)
        self.closed = False

    # ---------------------------------------------------------------- config
    def set_conditions(self, indices: int | Sequence[int] | None = None, **kwargs: Any) -> None:
        """The single env's ``set_conditions`` for the sub-envs ``indices`` (default: all), effective at their
        next reset; validated at once for each (ConfigError, that sub-env unchanged)."""
        for i in self._indices(indices):
            self._conditions[i].update(**kwargs)

    def get_attr(self, name: str, indices: int | Sequence[int] | None = None) -> tuple[Any, ...]:
        """Per sub-env ``indices`` (default: all): one of :data:`ATTRIBUTES` (the next episode's limits, model and
        config; the running episode's seed)."""
        if name not in ATTRIBUTES:
            raise AttributeError(f"{name!r}: the vector env's sub-envs expose {', '.join(ATTRIBUTES)}")
        out: list[Any] = []
        for i in self._indices(indices):
            c = self._conditions[i]
            if name == "config":
                out.append(copy.deepcopy(c.config))  # a copy: change a sub-env's config with set_conditions
            elif name == "episode_seed":
                out.append(int(self._episode_seeds[i]))
            else:
                out.append(getattr(c.settings, {"acceleration_limits": "mode", "traffic_acceleration_limits":
                                                "traffic_mode", "acceleration_model": "model"}[name]))
        return tuple(out)

    def call(self, name: str, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        """``set_conditions`` (``indices=`` a keyword) or an attribute of :meth:`get_attr`, for every sub-env."""
        if name == "set_conditions":
            indices = kwargs.pop("indices", None)
            self.set_conditions(indices, **kwargs)
            return tuple(None for _ in self._indices(indices))
        return self.get_attr(name)

    def _indices(self, indices: int | Sequence[int] | None) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        out = [indices] if isinstance(indices, int | np.integer) else list(indices)
        for i in out:
            if not 0 <= int(i) < self.num_envs:
                raise IndexError(f"sub-env {i} of {self.num_envs}")
        return [int(i) for i in out]

    # ---------------------------------------------------------------- episodes
    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Reset every sub-env: ``seed`` s gives sub-env i the episode seed s + i, a list one per sub-env, None the
        next seeds of their streams. Returns the observations (num_envs, n) and the infos.

        ``options={"reset_mask": mask}`` (Gymnasium's ``SyncVectorEnv`` idiom; a bool array of shape
        (num_envs,)) resets only the sub-envs where ``mask`` is true, each with its entry of ``seed`` (a list),
        and leaves the others' episodes running; ``episode_seed`` is then masked to the reset ones. No other
        option is accepted."""
        mask = self._reset_mask(options)
        seeds = self._seeds(seed)  # every seed checked before any sub-env is reset
        for i, s in enumerate(seeds):
            if mask[i]:
                self._reset_one(i, s)
        self._started = True
        infos = self._full_infos() if self.info_mode == "full" else {}
        infos["episode_seed"], infos["_episode_seed"] = self._episode_seeds.copy(), mask
        return self._core.observations(), infos

    def _seeds(self, seed: Any) -> list[int | None]:
        """The episode seed of each sub-env from ``reset``'s ``seed`` (:meth:`reset`): ConfigError naming ``seed``
        unless each is None or an integer in [0, 2**63) (numpy integers included, bools not)."""
        def one(value: Any, field: str) -> int | None:
            if value is None:
                return None
            if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
                raise ConfigError(field, f"must be None or a non-negative integer, got {show(value)}")
            if not 0 <= int(value) < 2**63:
                raise ConfigError(field, f"must lie in [0, 2**63), got {int(value)}")
            return int(value)

        if seed is None or isinstance(seed, int | np.integer | bool | np.bool_ | float | str):
            first = one(seed, "seed")
            return [None if first is None else one(first + i, "seed") for i in range(self.num_envs)]
        try:
            values = list(seed)
        except TypeError:
            raise ConfigError("seed", f"must be None, an integer or one per sub-env, got {show(seed)}") from None
        if len(values) != self.num_envs:
            raise ConfigError("seed", f"{len(values)} seeds for {self.num_envs} sub-envs")
        return [one(v, f"seed[{i}]") for i, v in enumerate(values)]

    def _reset_mask(self, options: dict[str, Any] | None) -> NDArray[np.bool_]:
        """The sub-envs a reset resets: all, or ``options["reset_mask"]`` (checked; the first reset resets all)."""
        if not options:
            return self._all_true
        unknown = sorted(set(options) - {"reset_mask"})
        if unknown:
            raise ConfigError(f"options.{unknown[0]}", "is not a reset option of the departure vector env "
                              "(reset_mask)")
        mask = options["reset_mask"]
        if not isinstance(mask, np.ndarray) or mask.dtype != np.bool_ or mask.shape != (self.num_envs,):
            raise ConfigError("options.reset_mask", f"must be a bool numpy array of shape ({self.num_envs},)")
        if not self._started and not mask.all():
            raise ConfigError("options.reset_mask", "the first reset must reset every sub-env")
        if not mask.any():
            raise ConfigError("options.reset_mask", "must be true for at least one sub-env")
        return mask.copy()

    def _reset_one(self, i: int, seed: int | None) -> None:
        """A new episode of sub-env ``i`` from ``seed`` (None: the next seed of its stream)."""
        core = self._core
        episode_seed = core.episode_seed(i, None) if seed is None else seed
        rng, _ = seeding.np_random(episode_seed)  # gymnasium checks an explicit seed
        if seed is not None:
            core.episode_seed(i, seed)  # seeds the stream of training seeds
        c = self._conditions[i]
        c.sync()  # keys of its config changed in place (get_attr("config")) are taken up, or refused
        core.reset(i, c.settings, c.registry, rng, int(episode_seed))
        self._episode_seeds[i] = int(episode_seed)

    def step(self, actions: Any) -> tuple[NDArray[np.float32], NDArray[np.float64], NDArray[np.bool_],
                                          NDArray[np.bool_], dict[str, Any]]:
        """One policy step of every sub-env, auto-resetting those whose episode ends (module docstring)."""
        if not self._started:
            raise RuntimeError("call reset() before step()")
        core = self._core
        core.step(self._action_levels(actions))
        rewards, terminated, truncated = core.reward.copy(), core.terminated.copy(), core.truncated.copy()
        done = np.nonzero(terminated | truncated)[0]
        infos: dict[str, Any] = {}
        if done.size:
            final_obs = np.full(self.num_envs, None, dtype=object)
            for i in done:
                final_obs[i] = core.observation(int(i))
            keys = None if self.info_mode == "full" else EPISODE_FIELDS
            final_info = self._scatter(core.info_arrays(done, keys), done)
            for i in done:
                self._reset_one(int(i), None)
            mask = np.zeros(self.num_envs, dtype=bool)
            mask[done] = True
            infos.update(final_obs=final_obs, _final_obs=mask, final_info=final_info, _final_info=mask)
        if self.info_mode == "full":
            infos.update(self._full_infos())
            if done.size:
                seeds = np.zeros(self.num_envs, dtype=np.int64)
                seeds[done] = self._episode_seeds[done]
                infos["episode_seed"], infos["_episode_seed"] = seeds, infos["_final_obs"]
        return core.observations(), rewards, terminated, truncated, infos

    def _action_levels(self, actions: Any) -> NDArray[np.float64]:
        """The batch of actions (checked against the action space) as the levels of the step, one per sub-env
        (:meth:`envs.departure.core.DepartureCore.step_levels`)."""
        if not isinstance(self.single_action_space, spaces.Discrete):
            check_action(self.action_space, actions)
            return self._core.step_levels(self._action, np.asarray(actions, dtype=np.float64).reshape(self.num_envs))
        arr = np.asarray(actions)
        n = int(self.single_action_space.n)
        if arr.shape != (self.num_envs,) or arr.dtype.kind not in "iu" or arr.min() < 0 or arr.max() >= n:
            raise ActionError(f"{self.action_space} needs {self.num_envs} integers in [0, {n - 1}], "
                              f"got {np.array2string(arr, threshold=8)}")
        return self._core.step_levels(self._action, arr.astype(np.int64))

    # ---------------------------------------------------------------- infos
    def _full_infos(self) -> dict[str, Any]:
        """Every info entry of every sub-env, with the all-true masks."""
        out: dict[str, Any] = {}
        for key, value in self._core.info_arrays().items():
            out[key], out[f"_{key}"] = value, self._all_true
        return out

    def _scatter(self, arrays: dict[str, Any], index: NDArray[np.int64]) -> dict[str, Any]:
        """The info arrays of the sub-envs ``index`` as arrays over all sub-envs (zeros / None elsewhere), masked."""
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[index] = True
        out: dict[str, Any] = {}
        for key, value in arrays.items():
            full = (np.full(self.num_envs, None, dtype=object) if value.dtype == object
                    else np.zeros((self.num_envs, *value.shape[1:]), dtype=value.dtype))
            full[index] = value
            out[key], out[f"_{key}"] = full, mask
        return out

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release (no worker processes)."""


def make_vector_env(num_envs: int = 16, config: dict[str, Any] | None = None, info: str = "full",
                    **kwargs: Any) -> DepartureVectorEnv:
    """The vector entry point of ``maxaccel/IntersectionDeparture-v0`` (``gym.make_vec(..., vectorization_mode=
    "vector_entry_point")``): a :class:`DepartureVectorEnv`; ``render_mode`` is refused (the vector env does not
    render, make single envs for that)."""
    if kwargs.get("render_mode") is not None:
        raise ConfigError("render_mode", "the departure vector env does not render; make single envs to render")
    unknown = set(kwargs) - {"render_mode"}
    if unknown:
        raise ConfigError(sorted(unknown)[0], "is not a keyword of the departure vector env (num_envs, config, info)")
    return DepartureVectorEnv(num_envs, config, info)

