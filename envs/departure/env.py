"""The ``maxaccel/IntersectionDeparture-v0`` environment: a gymnasium ``Env`` on the departure simulator.

The env is a batch of one of the simulator's batched core (:class:`envs.departure.core.DepartureCore`),
the same code the vector env (:class:`envs.departure.vector.DepartureVectorEnv`) runs for many episodes
at once. ``step`` follows highway-env's ``AbstractEnv.step`` template inside the core: the frames of one
policy period, then the reward, termination, truncation, observation and info. :attr:`lanes`,
:attr:`ego` and :attr:`queue` are live views of the episode's vehicles (:mod:`envs.departure.traffic`).
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from envs.accel_limits import LimitsRegistry
from envs.action_check import check_action
from envs.bounds import VehicleBound
from envs.categories import CATEGORIES, VehicleCategory
from envs.checks import key_text, show
from envs.departure.arrivals import PriorityArrivals
from envs.departure.bound_tables import Descriptor
from envs.departure.conditions import Conditions
from envs.departure.config import DEFAULT_CONFIG, DepartureSettings
from envs.departure.core import DepartureCore
from envs.departure.render import Viewer, render_scene
from envs.departure.road import DRIVER_EYE_BEHIND_FRONT_M, Route, SignalTiming, make_route
from envs.departure.state import EGO, GRADE_EP, QN, TIME
from envs.departure.traffic import LaneTraffic, RouteVehicle
from envs.grade import GradeProfile


class IntersectionDepartureEnv(gym.Env[np.ndarray, Any]):
    """Depart from a minor-road stop line into crossing priority traffic, with realistic acceleration.

    **Scene** (:mod:`envs.departure.road`): a four-leg junction; a two-way major road (one lane per
    direction, 300 m simulated) and the ego on the south minor approach, at standstill with its
    front bumper on the stop line (or behind ``queue_length`` queued vehicles). Control is a stop
    sign (pure gap acceptance) or a signal that turns green after a random wait
    (``signal_wait_s``) once the major road has had yellow (3.5 s) and all-red (2 s), so crossing
    traffic has cleared. The scene plane rises north by the episode's ``grade_pct``: the approach
    and the junction lie on that grade (uphill for the ego when positive), the major road is level
    along its axis. Manoeuvres: ``straight`` (crosses both lanes), ``left`` (crosses eastbound,
    merges into westbound), ``right`` (merges into eastbound).

    **Action space** (``action``, :mod:`envs.departure.actions`): ``{"type": "DepartureAction"}`` (default), the
    env's own: ``action_type="continuous"``: ``Box(-1, 1, (1,), float32)``, the
    longitudinal acceleration command u (steering follows the route). ``"discrete"``:
    ``Discrete(5)``, u in (-1, -0.5, 0, 0.5, 1) (brake, ease, hold, half, full). ``action_mapping``:
    ``"nominal"``: u >= 0 -> u x high, u < 0 -> |u| x low of the fixed
    ``nominal_acceleration_range_mps2`` (default [-5, 5] m/s², highway-env's ContinuousAction range),
    so the command can exceed what the vehicle can do; ``"feasible"``: the same piecewise-linear map
    onto the *current* feasible range [braking bound, a_max(v)], recomputed every frame, so u = 1 is
    always "full throttle". Both: u = 0 -> 0 m/s². Or highway-env's longitudinal types: ``{"type":
    "ContinuousAction"}`` (``Box(-1, 1, (1,), float32)`` mapped linearly onto ``acceleration_range``, default [-5, 5]
    m/s²), ``"DiscreteAction"`` (``Discrete(actions_per_axis)``, default 3, the same map) or ``"DiscreteMetaAction"``
    (``Discrete(3)``: 0 SLOWER, 1 IDLE, 2 FASTER among ``target_speeds``, default intersection-v2's [0, 4.5, 9] m/s,
    tracked every frame by highway-env's ``MDPVehicle`` controller, command 1/0.6 s x (target - speed)); ``lateral``
    must be absent or false. Every type's command is then clipped to the bounds (below).
    An action outside the action space (wrong shape, dtype, NaN, out of [-1, 1], None, ...) is refused
    with :class:`envs.action_check.ActionError` before anything moves.

    **Bounds** (``acceleration_limits``): ``"realistic"``: above a_max(v, grade, load, μ) of the ego's
    category under ``acceleration_model`` (below), below -(min(b_brake, mu g cos a) + g sin a) (see
    :mod:`envs.bounds`); traffic likewise. ``"stock"``: highway-env's idealized limits,
    ego +-5 m/s², traffic IDM clipped at +-6 m/s², grade without effect. Both: sizes and IDM
    parameters per category, and nobody rolls backwards.

    **Traffic limits** (``traffic_acceleration_limits``): ``"same"`` (default: the traffic follows
    ``acceleration_limits``, as before the key existed), ``"stock"`` or ``"realistic"``: the priority
    traffic and the queue vehicles take this mode whatever the ego's, so the ego's limits can be
    switched alone. The traffic's braking bound per mode: stock 6 m/s² for every category
    (``envs.departure.traffic.STOCK_TRAFFIC_ACC_MPS2``, highway-env 1.12.1 ``IDMVehicle.ACC_MAX``);
    realistic min(b_brake, μ g) on the level major road, b_brake the category's
    ``brake_decel_mps2`` (:mod:`envs.categories`): cars 8 m/s² (engineering choice, μ-limited ABS stop,
    above the UN R13-H minimum of 6.43 m/s² for M1), V3 5 m/s² (UN R13 minimum for category N).
    The random numbers drawn do not depend on either mode: with the traffic's mode fixed, the same seed
    gives the same traffic whatever the ego's mode as long as the ego does not interact with it.

    ``acceleration_model`` (realistic mode): ``"envelope"`` (default; the best audit figures, docs/validation.md),
    ``"gear_spline"`` or ``"eq3"`` (to reproduce the paper); the models: :mod:`envs.accel_limits`.

    **Observation space** (``observation``): ``{"type": "DepartureObservation"}`` (default), the env's own
    ``Box(-5, 5, (n,), float32)``, see :mod:`envs.departure.observation`: the
    switchable ego features, scene features (route position, vehicle ahead, signal state,
    time, manoeuvre, conflict kinds) and the kinematics of the ``vehicles_per_lane`` nearest priority
    vehicles per major lane. n = 74 with the defaults. ``observation_features``: ``"onboard"``
    (default: what the driver of that vehicle knows: speed, applied_acceleration, last_command,
    grade, category, load), ``"privileged"`` (onboard + **a_max**, the exact current upper bound,
    which only the simulator knows; n = 75, the layout of the shipped policies), or a mapping of
    switches on top of "onboard" (e.g. ``{"a_max": True, "load": False}``). a_max is 5 m/s² (1.0)
    in every stock-mode step, so a policy trained on it in stock mode sees unseen values under
    realistic limits; no other entry is constant in one limits mode and varying in the other
    (tests/envs/test_departure_observation_artefacts.py). Normalizers should floor every entry's
    variance at :data:`envs.departure.observation.OBS_VARIANCE_FLOOR`. Or highway-env's ``{"type": "Kinematics",
    ...}`` (:mod:`envs.departure.kinematics`): ``Box(-inf, inf, (vehicles_count, features), float32)``, the ego's row
    first, then the nearest vehicles (queue and priority traffic the driver sees), with highway-env's features,
    normalization and defaults, in highway-env's frame (x east, y south); ``intersection-v2``'s observation config
    gives its (15, 7) space, so a policy written for it runs here unchanged. The vector env gives the same
    observations.

    **Priority traffic** (:mod:`envs.departure.traffic`, :mod:`envs.departure.arrivals`): Poisson
    arrivals of ``traffic_flow_vph`` per direction (shifted-exponential headways, >= 1 s; a vehicle
    enters the simulated road once it has its IDM desired gap, so flows above the IDM lane capacity,
    about 1440 veh/h with the default mix at 13.89 m/s, queue upstream), categories from
    ``traffic_mix``, IDM at ``traffic_speed_mps`` +- 10 %. A driver reacts to a minor-road vehicle that
    has committed (front > 0.5 m past the stop line) and not yet cleared its lane, after a reaction
    time uniform in [0.7, 1.5] s, braking with IDM up to its own realistic braking bound. With
    ``inattentive_share`` p (default 0) each priority driver is inattentive with probability p: it
    reacts after 1.5-2.5 s and brakes for a minor-road vehicle at most 3.4 m/s² (never less than its
    leader or the signal's stop line require); the constants and sources:
    :data:`envs.departure.traffic.INATTENTIVE_REACTION_TIME_RANGE_S`,
    :data:`~envs.departure.traffic.INATTENTIVE_MAX_DECEL_MPS2`. Its braking for the ego then never
    exceeds the hard-braking threshold, so its failures show as crashes and short ``pet_s``. The
    inattention draws come from their own generator (spawned from the episode's at reset): every
    share gives the same vehicles, speeds and headways, and share 0 draws nothing. Traffic never
    crashes into traffic (tested over seeded episodes, also at 1800 veh/h and with every driver
    inattentive).

    **Sight** (``occlusion``, :class:`envs.departure.road.Occlusion`): None (default, clear sight) or
    ``{"corner_lateral_m": a, "corner_setback_m": b}``: a building corner on each side of the minor
    approach, a [m] (>= 3.5, the minor road's edge) from the minor road's centreline and b [m] (>= 0)
    back from the major road's near edge, each building filling the quadrant beyond its corner. A
    priority vehicle is visible iff the straight line from the ego driver's eye (2.4 m behind the front
    bumper, AASHTO Green Book 2018 §9.5.3) to any of its four footprint corners misses both buildings; the
    observation shows only visible vehicles (a hidden one is absent, like one beyond the road), and
    ``info`` reports both the ground truth and the visible view. The eye at the stop line is 4.9 m back
    from the major road's edge, so a setback of 4.9 m or more hides nothing there.

    **Reward** (weights ``reward``; defaults, units and reasons in :class:`envs.departure.config.RewardWeights`
    and docs/envs.md). Every term is per second of simulated time or once per event, so the return of
    a trajectory does not depend on ``simulation_frequency`` or ``policy_frequency``
    (:func:`envs.departure.metrics.step_reward`); per policy step: ``progress`` x Δs / (s_exit - s_start)
    (sums to ``progress`` on arrival) + ``time`` x Δt (the step's simulated seconds) + ``jerk`` x Σ |Δa|
    (∫ |jerk| dt of the applied ego acceleration, m/s², counted up to ``jerk_variation_cap_mps2`` per
    episode) + ``imposed_decel`` x the growth of max(0, d_max - ``imposed_decel_threshold_mps2``) (sums to
    that excess over the episode)
    + ``hard_braking`` (once, when d_max first exceeds the threshold) + ``arrival`` (once, on arrival)
    + ``collision`` (once, on crash or red-light violation). d_max: the episode's largest deceleration of
    a priority vehicle whose binding IDM constraint is the ego. A crash returns less than any successful
    episode: weights for which it might not are refused (the bound: :class:`~envs.departure.config.RewardWeights`).

    **Start state**: ego at rest, category/load from ``ego_category``/``ego_load_kg``, grade from
    ``grade_pct``, manoeuvre from ``manoeuvre``, flow from ``traffic_flow_vph`` (number or
    [low, high], uniform per episode); priority traffic pre-placed at its headway distribution.

    **Episode end**: *terminated* on a crash of the ego, a red-light violation (signal variant:
    entering the major road before green) or arrival at the configured exit (front bumper
    30 m past the junction area); *truncated* when ``duration_s`` (default 30 s) has elapsed.

    **Info** (every step): ``accel_at_bound`` (last frame: the applied ego acceleration equals the
    upper or lower bound while the command asked for more), ``applied_acceleration_mps2``,
    ``command_acceleration_mps2``, ``a_max_mps2``, ``a_min_mps2``, ``speed_mps``, ``grade_pct``,
    ``ego_category``, ``ego_load_kg``, ``manoeuvre``, ``acceleration_limits``,
    ``traffic_acceleration_limits`` (resolved: "stock" | "realistic"), ``acceleration_model``,
    ``surface_mu``, ``signal_green``,
    ``lag_s`` (per lane (E, W): time until the next priority vehicle reaches the ego's conflict
    area at its speed; inf if none or no conflict; ground truth), ``lag_visible_s`` (per lane: the same
    for the next priority vehicle the ego's driver sees, :class:`~envs.departure.road.Occlusion`; equal to
    ``lag_s`` without ``occlusion``), ``visible_vehicles`` (per lane: how many of its simulated vehicles the
    driver sees; all without ``occlusion``), ``lag_inattentive`` (per lane: the vehicle of ``lag_s`` is
    inattentive), ``conflict_occupied`` (per lane, ground truth),
    ``ego_clear_time_s`` (per lane: time the ego needs from rest at the stop line at full throttle
    to clear that lane's conflict area; computed at reset), ``leader_gap_m``, ``traffic_crashes``,
    ``elapsed_s``; and with running values, final at the last step: ``is_success`` (arrived at the
    configured exit), ``crashed``, ``red_light_violation``, ``clear_or_elapsed_s`` (from the start
    until the ego's rear passed the end of the junction area; **if never, the elapsed episode time**,
    a censored value: check ``cleared``; the evaluation metric ``time_to_clear_s`` is defined in
    :mod:`agents.evaluate`), ``cleared`` (bool),
    ``max_decel_imposed_mps2`` (largest deceleration of a priority vehicle attributable to the
    ego, positive, 0 if none), ``jerk_rms`` (ego, m/s³, over all frames so far); safety
    (:mod:`envs.departure.metrics`): ``safe_success`` (arrived, no crash, no red-light violation,
    ``max_decel_imposed_mps2`` <= 3.4 m/s²), ``hard_braking_events`` / ``severe_braking_events``
    (runs of frames in which the ego imposes a deceleration > 3.4 m/s² / >= 6 m/s²), ``pet_s``
    (post-encroachment time at the ego's conflict areas, s, after the FHWA SSAM report; inf if no
    priority vehicle passed before or after the ego), ``committed`` (the ego's front bumper passed
    0.5 m beyond the stop line), ``accepted_lag_s`` (per lane: ``lag_s`` at that frame; inf before),
    ``short_lag_accepted`` (some accepted lag < that lane's ``ego_clear_time_s``).

    **Config keys**: see :data:`envs.departure.config.DEFAULT_CONFIG` and docs/envs.md; an unknown key is refused
    with the nearest valid one suggested. ``set_conditions(**kwargs)`` changes any key except the spaces' keys
    (``observation``, ``action``, ``action_type``, ``observation_features``, ``vehicles_per_lane``) between episodes
    (validated at once, effective at the next reset; ``VecEnv.env_method``). As in highway-env,
    ``env.unwrapped.configure(cfg)``, ``env.unwrapped.config.update(cfg)`` and ``reset(options={"config": cfg})``
    take effect at the next ``reset()``, the spaces' keys too (that reset rebuilds ``observation_space`` and
    ``action_space``, as highway-env's ``define_spaces``); ``configure`` checks at once (ConfigError, nothing
    changed), a change in place is checked at that reset (ConfigError naming the key). A key changed in place counts
    as given explicitly (``split`` goes underneath it).

    **Rendering**: ``render_mode="rgb_array"``: a top view (210, 1050, 3) uint8 of the whole simulated major road,
    ±150 m around the junction, and 45 m of the minor approach (:mod:`envs.departure.render`); priority vehicles in
    their category's colour (V1 light blue, V2 violet, V3 orange), the ego green, the queue yellow, a legend;
    ``gymnasium.wrappers.RecordVideo`` records it at ``render_fps`` = ``policy_frequency``. ``"human"``: the same in
    a pygame window, drawn at every reset and step (also headless under ``SDL_VIDEODRIVER=dummy``).

    **Splits and episode seeds** (:mod:`envs.departure.splits`): ``split`` (``"easy"``, ``"standard"``,
    ``"hard"``) applies an official benchmark split's scenario settings underneath the keys given
    explicitly, so an explicit key overrides the split (``set_conditions(split=...)`` too). Every
    episode's whole scenario derives from one episode seed, ``info["episode_seed"]`` at the reset:
    ``reset(seed=s)`` runs seed s; ``reset()`` draws the next seed from a per-env stream of training seeds
    in [0, 2**31), itself seeded by the last ``reset(seed=s)``; the splits publish their evaluation seeds
    in [2**31, 2**32).

    **Version history**: v0 (maxaccel 0.1.0): first release. Own light-weight simulator on fixed
    routes (no highway-env road network); categories, bounds and grade profiles from :mod:`envs`.
    """


    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 2}

    def __init__(self, config: dict[str, Any] | None = None, render_mode: str | None = None) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError("render_mode", f"{show(render_mode)} is not one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self._conditions = Conditions(config, space_keys=True)
        st = self._conditions.settings
        #: settings of the running episode
        self._active = st
        self._core = DepartureCore(1, st.features, st.vehicles_per_lane, st.kinematics)
        self.observation_space: spaces.Space[Any] = self._core.observation_space()
        self.action_space: spaces.Space[Any] = st.action.space()
        self._spaces = _spaces_key(st)
        self.metadata = {**type(self).metadata, "render_fps": st.policy_hz}
        #: the two major lanes (eastbound, westbound): live views of the core's arrays
        self.lanes = [LaneTraffic(k, self._core.state, 0, owner=self) for k in range(2)]
        self._ego: RouteVehicle | None = None
        self.episode_seed: int | None = None  #: the seed of the running episode
        self._viewer: Viewer | None = None

    # ---------------------------------------------------------------- configuration
    @classmethod
    def default_config(cls) -> dict[str, Any]:
        """A copy of :data:`envs.departure.config.DEFAULT_CONFIG`."""
        return copy.deepcopy(DEFAULT_CONFIG)

    def set_conditions(self, **kwargs: Any) -> None:
        """Update config entries (limits mode, grade, ego category/load, flow, ...) for the next reset.

        Validated at once (ConfigError, config unchanged). Keys that change the spaces are refused.
        Usable as ``vec_env.env_method("set_conditions", acceleration_limits="stock", grade_pct=4.0)``.
        ``split=NAME`` switches the split underneath every key given explicitly so far (at construction
        or here), which keep their values.
        """
        self._conditions.update(**kwargs)

    def configure(self, config: Mapping[str, Any] | None) -> None:
        """highway-env's ``configure``: merge ``config`` (and the keys changed in place in :attr:`config`) into the
        keys given so far, checked at once (ConfigError, nothing changed); effective at the next reset, the spaces'
        keys too (that reset rebuilds the spaces)."""
        self._conditions.configure({} if config is None else config)

    @property
    def config(self) -> dict[str, Any]:
        """The config of the next episode: the defaults under the split under the keys given explicitly. A plain
        dict: a key changed in place (``config.update(cfg)``, highway-env's idiom) is taken up at the next reset."""
        return self._conditions.config

    @property
    def _settings(self) -> DepartureSettings:
        """The validated settings of the next episode."""
        return self._conditions.settings

    @property
    def _registry(self) -> LimitsRegistry:
        """The limits of the next episode."""
        return self._conditions.registry

    @property
    def acceleration_limits(self) -> str:
        """The ego's mode of the next episode, ``"stock"`` or ``"realistic"``."""
        return self._settings.mode

    @property
    def traffic_acceleration_limits(self) -> str:
        """The traffic's mode of the next episode (``traffic_acceleration_limits`` resolved), ``"stock"`` or
        ``"realistic"``."""
        return self._settings.traffic_mode

    @property
    def acceleration_model(self) -> str:
        """The limits model of the next episode (:data:`dynamics.limits.MODELS`), e.g. ``"envelope"``."""
        return self._settings.model

    # ---------------------------------------------------------------- bounds of the running episode
    def traffic_bound(self, category: VehicleCategory, load_kg: float) -> VehicleBound | None:
        """The bound of a priority or queue vehicle of the running episode (None: stock limits)."""
        return self._core.traffic_bound(0, category, load_kg)

    def _bound(self, name: str, load_kg: float) -> VehicleBound | None:
        """The bound of a ``name`` priority or queue vehicle with ``load_kg`` [kg] (None: stock limits)."""
        return self.traffic_bound(CATEGORIES[name], load_kg)

    def descriptor_of(self, bound: VehicleBound) -> Descriptor:
        """The core's bound descriptor of ``bound``, a bound of the running episode's registry."""
        episode = self._core.episodes[0]
        registry = self._registry if episode is None else episode.registry
        return self._core.descriptor(registry, bound.category, bound.load_kg, True, bound.surface_mu)

    # ---------------------------------------------------------------- episodes
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """A new episode (class docstring: seeds); ``options={"config": cfg}`` is :meth:`configure` first, and a config
        changed in place is checked (ConfigError naming the key) and taken up, the spaces rebuilt if it changed them."""
        for key in options or {}:
            if key != "config":
                raise ConfigError(f"options.{key_text(key)}", "is not a reset option of the departure env (config)")
        if options and "config" in options:
            self.configure(options["config"])
        self._conditions.sync()
        self._rebuild_spaces(self._settings)
        episode_seed = self._core.episode_seed(0, seed) if seed is None else seed
        super().reset(seed=episode_seed)  # gymnasium checks an explicit seed
        if seed is not None:
            self._core.episode_seed(0, seed)  # seeds the stream of training seeds
        self._active = st = self._settings
        self._core.reset(0, st, self._registry, self.np_random, int(episode_seed))
        self.episode_seed = int(episode_seed)
        episode = self._core.episodes[0]
        assert episode is not None
        self._ego = RouteVehicle(self._core.state, 0, EGO, episode.route, _ProfileAt(episode.route, episode.grade_pct),
                                 self._ego_bound)
        if self.render_mode == "human":
            self.render()
        return self._core.observation(0), {**self._core.info(0), "episode_seed": self.episode_seed}

    def _rebuild_spaces(self, st: DepartureSettings) -> None:
        """The spaces and the core's observation of ``st`` if they differ from the running ones (highway-env's
        ``define_spaces`` at reset), and ``render_fps`` (its ``policy_frequency``)."""
        key = _spaces_key(st)
        if key[0] != self._spaces[0]:
            self._core.set_observation(st.features, st.vehicles_per_lane, st.kinematics)
            self.observation_space = self._core.observation_space()
        if key[1] != self._spaces[1]:
            self.action_space = st.action.space()
        self._spaces = key
        self.metadata = {**self.metadata, "render_fps": st.policy_hz}

    def _ego_bound(self, category: VehicleCategory, load_kg: float) -> VehicleBound | None:
        return self._core.ego_bound(0, category, load_kg)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._ego is None:
            raise RuntimeError("call reset() before step()")
        check_action(self.action_space, action)
        core = self._core
        actions: NDArray[Any]
        if isinstance(self.action_space, spaces.Discrete):
            actions = np.array([int(action)], dtype=np.int64)
        else:
            actions = np.asarray(action, dtype=np.float64).reshape(1)
        core.step(core.step_levels(self._active.action, actions))
        out = (core.observation(0), float(core.reward[0]), bool(core.terminated[0]), bool(core.truncated[0]),
               core.info(0))
        if self.render_mode == "human":
            self.render()
        return out

    # ---------------------------------------------------------------- the running episode
    @property
    def ego(self) -> RouteVehicle | None:
        """The ego (a live view; None before the first reset)."""
        return self._ego

    @property
    def queue(self) -> list[RouteVehicle]:
        """The minor-road queue ahead of the ego, front first (live views)."""
        if self._ego is None:
            return []
        straight = make_route("straight")
        grade = GradeProfile.constant(self._core.state.env_f[0, GRADE_EP]).at
        return [RouteVehicle(self._core.state, 0, j, straight, grade, self.traffic_bound)
                for j in range(int(self._core.state.env_i[0, QN]))]

    @property
    def _arrivals(self) -> PriorityArrivals | None:
        """The arrival streams of the running episode."""
        episode = self._core.episodes[0]
        return None if episode is None else episode.arrivals

    @property
    def t_s(self) -> float:
        """Episode time [s]."""
        return float(self._core.state.env_f[0, TIME])

    @property
    def signal(self) -> SignalTiming | None:
        """The signal of the running episode (None: stop sign)."""
        episode = self._core.episodes[0]
        return None if episode is None else episode.signal

    @property
    def ego_clear_time_s(self) -> tuple[float, ...]:
        """Per major lane: time [s] the ego needs from rest at the stop line at full throttle to clear that
        lane's conflict area (computed at reset)."""
        return (math.inf, math.inf) if self._ego is None else self._ego.clear_times_s

    def _minor_green(self) -> bool:
        """The minor approach may go (always without a signal)."""
        return self.signal is None or self.signal.minor_green(self.t_s)

    def _visibility(self) -> list[NDArray[np.bool_]] | None:
        """Per lane, which priority vehicles the ego's driver sees past the ``occlusion`` buildings, from its
        eye :data:`envs.departure.road.DRIVER_EYE_BEHIND_FRONT_M` behind the front bumper (None without
        ``occlusion``: all)."""
        occlusion = self._active.occlusion
        if occlusion is None or self._ego is None:
            return None
        ego = self._ego
        eye_x, eye_y = ego.route.point(ego.front_m - DRIVER_EYE_BEHIND_FRONT_M)
        return [lane.visible(occlusion, eye_x, eye_y) for lane in self.lanes]

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """``render_mode="rgb_array"``: a top view (H, W, 3) uint8 (:mod:`envs.departure.render`); ``"human"``: the
        same in a pygame window (returns None)."""
        if self.render_mode is None or self._ego is None:
            return None
        state = None if self.signal is None else ("green" if self._minor_green() else "red")
        ego, st = self._ego, self._active
        grade = float(self._core.state.env_f[0, GRADE_EP])
        legend = f"ego: {ego.category.name}, {ego.load_kg:.0f} kg, grade {grade:+.1f} %, {st.mode} limits"
        frame = render_scene(ego, self.queue, self.lanes, state, st.occlusion, self._visibility(), legend)
        if self.render_mode == "rgb_array":
            return frame
        if self._viewer is None:
            self._viewer = Viewer("maxaccel/IntersectionDeparture-v0")
        self._viewer.show(frame)
        return None

    def close(self) -> None:
        """Close the ``human`` window, if any."""
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
        super().close()


def _spaces_key(st: DepartureSettings) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    """What fixes the observation space and the action space of ``st``."""
    return (st.features, st.vehicles_per_lane, st.kinematics), st.action.same_space


class _ProfileAt:
    """grade_pct(s) [%] of a route's grade profile (:meth:`envs.departure.road.Route.grade_profile`), built on first
    use (the core reads the profile's points; this is for inspection and rendering)."""

    def __init__(self, route: Route, grade_pct: float) -> None:
        self._route, self._grade_pct = route, grade_pct
        self._profile: GradeProfile | None = None

    def __call__(self, s_m: float) -> float:
        if self._profile is None:
            self._profile = self._route.grade_profile(self._grade_pct)
        return self._profile.at(s_m)
