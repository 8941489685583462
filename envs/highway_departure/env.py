"""The ``maxaccel/HighwayDeparture-v0`` environment: the departure task on highway-env's ``AbstractEnv``."""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from highway_env.envs.common.abstract import AbstractEnv
from highway_env.envs.common.observation import observation_factory
from highway_env.road.road import Road
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from envs.action_check import check_action
from envs.bounds import VehicleBound
from envs.categories import VehicleCategory
from envs.highway_departure.action import make_action_type
from envs.highway_departure.config import (
    HighwayDepartureSettings,
    check_keys,
    compose,
    default_config,
    make_registry,
)
from envs.highway_departure.observation import DepartureObservation
from envs.highway_departure.road import MAJOR_LENGTH_M, MAJOR_STOP_S_M, MAJOR_Y_M, Route, build_network, road_grade
from envs.highway_departure.shared import (
    AT_LINE_M,
    AT_REST_MPS,
    COMMIT_BEYOND_STOP_LINE_M,
    DRIVER_EYE_BEHIND_FRONT_M,
    GONE_BEYOND_EXIT_M,
    MANOEUVRES,
    QUEUE_GAP_MARGIN_S,
    STOCK_EGO_ACC_MPS2,
    STOCK_TRAFFIC_ACC_MPS2,
    YELLOW_STOP_DECEL_MPS2,
    DepartureSettings,
    EpisodeMetrics,
    SignalTiming,
    StepTally,
    TrafficParams,
    draw_training_seed,
    seed_stream,
    step_reward,
)
from envs.highway_departure.traffic import Arrival, ArrivalProcess, lag_s, visible
from envs.highway_departure.vehicles import (
    QUEUE_COLOUR,
    LaneContext,
    Obstacle,
    PriorityVehicle,
    QueueVehicle,
    clearing_time_s,
    ego_colour,
    lane_order,
)

#: the ego's command and bound coincide within this tolerance [m/s²] (``accel_at_bound``; the fast env's)
AT_BOUND_TOL_MPS2 = 1e-9
#: the env's id
ENV_ID = "maxaccel/HighwayDeparture-v0"


class HighwayDepartureEnv(AbstractEnv):
    """Depart from a minor-road stop line into crossing priority traffic: the task of
    ``maxaccel/IntersectionDeparture-v0`` on highway-env's ``AbstractEnv``, ``Road`` and ``RoadNetwork`` with our
    bounded highway-env vehicle classes.

    **Scene** (:mod:`envs.highway_departure.road`): the fast env's four-leg junction as a highway-env road
    network (x east, y south, highway-env's frame): a two-way major road, one lane per direction, ±150 m; the
    ego on the south minor approach at rest with its front bumper on the stop line (or behind ``queue_length``
    queued vehicles); routes ``straight``, ``left``, ``right``; exit 30 m past the junction area. The scene
    plane rises north by the episode's ``grade_pct`` (the network's ``maxaccel_grade``); the major road is
    level. Control ``stop_sign`` or ``signal`` (green after ``signal_wait_s``, the major road stopped before
    by 3.5 s yellow and 2 s all-red).

    **Vehicles** (:mod:`envs.highway_departure.vehicles`): the ego and the queue are highway-env vehicles of our
    bounded classes that follow their route exactly (highway-env's bicycle model cannot turn a semitrailer
    round these corners); the priority traffic is :class:`~envs.bounded_vehicle.BoundedIDMVehicle` subclasses
    with highway-env's lateral control and the fast env's IDM, reacting to a committed minor-road vehicle (front
    > 0.5 m past the stop line) after their reaction time (0.7-1.5 s; inattentive drivers 1.5-2.5 s and at most
    3.4 m/s² of braking for it), braking toward its conflict area. Arrivals: the fast env's process
    (:mod:`envs.highway_departure.traffic`). Collisions: highway-env's ``Road.step`` (rectangles, a current
    or predicted overlap).

    **Limits** (``acceleration_limits``, ``traffic_acceleration_limits``, ``acceleration_model``): realistic:
    a_max(v, grade, load, μ) and the friction-limited braking bound (:mod:`envs.bounds`); stock: ego
    ±5 m/s² (highway-env's ``ContinuousAction`` range), traffic highway-env's IDM clip ±6 m/s². Both: the
    categories' sizes and IDM parameters, nobody rolls back.

    **Action space**: ``action: {"type": "DepartureAction"}`` (default): the fast env's action
    (``action_type`` continuous ``Box(-1, 1, (1,), float32)`` or discrete ``Discrete(5)``; ``action_mapping``
    nominal or feasible). highway-env's ``ContinuousAction`` / ``DiscreteAction`` / ``DiscreteMetaAction``,
    longitudinal only (:mod:`envs.highway_departure.action`).

    **Observation space**: ``observation: {"type": "DepartureObservation"}`` (default): the fast env's vector,
    ``Box(-5, 5, (n,), float32)``, n = 74 with the defaults (``observation_features``, ``vehicles_per_lane``);
    or highway-env's ``Kinematics`` (e.g. ``intersection-v2``'s 15 x 7).

    **Reward, episode end, info, safety metrics, splits and seeds**: those of the fast env
    (:class:`envs.departure.env.IntersectionDepartureEnv`; the definitions of :mod:`envs.departure.metrics`):
    terminated on a crash, a red-light violation or arrival; truncated at ``duration_s``; info keys
    ``is_success``, ``crashed``, ``cleared``, ``clear_or_elapsed_s``, ``max_decel_imposed_mps2``,
    ``safe_success``, ``hard_braking_events``, ``severe_braking_events``, ``pet_s``, ``committed``,
    ``accepted_lag_s``, ``short_lag_accepted``, ``lag_s``, ``lag_visible_s``, ``ego_clear_time_s``,
    ``conflict_occupied``, ``speed_mps``, ``a_max_mps2``, ... (:meth:`_info`), plus highway-env's ``speed`` and
    ``action``; ``info["episode_seed"]`` at the reset. ``traffic_crashes`` counts the traffic vehicles highway-env
    marked crashed other than the ego's crash partners (the fast env counts overlapping pairs per frame).

    **Config** (:mod:`envs.highway_departure.config`): the fast env's keys with its values, defaults and
    errors, plus highway-env's ``observation``, ``action`` and rendering keys. As in highway-env,
    ``configure(cfg)``, ``config.update(cfg)`` and ``reset(options={"config": cfg})`` take effect at the next
    reset (``configure`` and :meth:`set_conditions` check at once, ``config.update`` at that reset).

    **Rendering**: ``human`` and ``rgb_array`` through highway-env's viewer, vehicles coloured by category
    (:data:`envs.bounded_vehicle.CATEGORY_COLOURS`, the ego green, the queue yellow, crashes red), the grade
    overlay and a legend.

    **Version history**: v0 (maxaccel 0.1.0): first release, highway-env 1.12.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 2}

    def __init__(self, config: dict[str, Any] | None = None, render_mode: str | None = None) -> None:
        self._explicit: dict[str, Any] = {}
        self._snapshot: dict[str, Any] = {}
        self._registry = make_registry(default_config())
        self._settings: HighwayDepartureSettings | None = None
        self._active: HighwayDepartureSettings | None = None  #: the running episode's (``_settings`` at its reset)
        self._active_registry = self._registry
        self._network = build_network()
        self._routes = {m: Route(m, self._network) for m in MANOEUVRES}
        self.queue: list[QueueVehicle] = []
        self.lanes: list[list[PriorityVehicle]] = [[], []]
        self.contexts = [LaneContext(0), LaneContext(1)]
        self.signal: SignalTiming | None = None
        self.metrics = EpisodeMetrics()
        self.t_s = 0.0
        self.ego_clear_time_s: tuple[float, ...] = (math.inf, math.inf)
        self._seed_stream: np.random.Generator | None = None
        self.episode_seed: int | None = None
        self._tally: StepTally | None = None
        super().__init__(config, render_mode)

    # ---------------------------------------------------------------- configuration
    @classmethod
    def default_config(cls) -> dict[str, Any]:
        """The fast env's config keys and highway-env's (:func:`envs.highway_departure.config.default_config`)."""
        return default_config()

    def configure(self, config: Mapping[str, Any] | None) -> None:
        """Merge ``config`` into the keys given so far and check the result at once (ConfigError, nothing
        changed); effective at the next reset. ``split`` switches the split underneath the explicit keys."""
        update = dict(check_keys({} if config is None else config))
        explicit = {**self._explicit, **copy.deepcopy(update)}
        candidate = compose(explicit)
        registry = self._registry
        if {"limits_files", "categories", "acceleration_model", "split"} & set(update):
            registry = make_registry(candidate)
        settings = HighwayDepartureSettings.parse(candidate, registry, explicit)
        if candidate["offscreen_rendering"] is None:
            candidate["offscreen_rendering"] = self.render_mode != "human"
        self.config, self._settings, self._registry, self._explicit = candidate, settings, registry, explicit
        self._snapshot = copy.deepcopy(candidate)

    def set_conditions(self, **kwargs: Any) -> None:
        """:meth:`configure` with keyword arguments, for ``VecEnv.env_method("set_conditions", grade_pct=4.0)``."""
        self.configure(kwargs)

    def _sync_config(self) -> None:
        """Take up the keys changed in ``self.config`` since the last check (highway-env's ``config.update``)."""
        changed = {k: v for k, v in self.config.items() if k not in self._snapshot or not _same(self._snapshot[k], v)}
        removed = [k for k in self._snapshot if k not in self.config]
        if removed:
            raise ConfigError(removed[0], "was deleted from the config; set it to a value instead")
        if changed:
            self.configure(changed)

    @property
    def settings(self) -> HighwayDepartureSettings:
        """The parsed config of the next episode."""
        assert self._settings is not None
        return self._settings

    @property
    def active(self) -> DepartureSettings:
        """The fast env's keys of the running episode, parsed (taken at its reset; :meth:`configure` changes the
        next episode's only)."""
        assert self._active is not None
        return self._active.departure

    @property
    def acceleration_limits(self) -> str:
        """The ego's mode of the next episode, ``"stock"`` or ``"realistic"``."""
        return self.settings.departure.mode

    def define_spaces(self) -> None:
        st = self.settings
        dep = st.departure
        if st.departure_observation:
            self.observation_type = DepartureObservation(self, dep.features, dep.vehicles_per_lane, dep.duration_s)
        else:
            self.observation_type = observation_factory(self, st.observation)
        self.action_type = make_action_type(self, st.action, dep)
        self.observation_space = self.observation_type.space()
        self.action_space = self.action_type.space()

    # ---------------------------------------------------------------- episode set-up
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[Any, dict[str, Any]]:
        """highway-env's reset on the episode seed: ``seed``, or the next seed of the training stream (the fast
        env's protocol, :mod:`envs.departure.splits`); ``options={"config": ...}`` configures first."""
        options = dict(options or {})
        if "config" in options:
            self.configure(options.pop("config"))
        self._sync_config()
        explicit = seed is not None
        if seed is None:
            if self._seed_stream is None:
                self._seed_stream = seed_stream(None)
            seed = draw_training_seed(self._seed_stream)
        obs, info = super().reset(seed=seed, options=options or None)
        if explicit:
            self._seed_stream = seed_stream(seed)
        self.episode_seed = seed
        return obs, {**info, "episode_seed": seed}

    def _bound(self, category: VehicleCategory, load_kg: float, mode: str) -> VehicleBound | None:
        """The realistic bound of a ``category`` vehicle with ``load_kg`` [kg] under ``mode`` (None: stock)."""
        if mode != "realistic":
            return None
        return VehicleBound.make(self._active_registry, category, load_kg, self.active.surface_mu)

    def _reset(self) -> None:
        self._active, self._active_registry = self.settings, self._registry
        dep = self.active
        rng = self.np_random
        self.t_s, self._frames = 0.0, 0
        manoeuvre = dep.manoeuvres[int(rng.integers(len(dep.manoeuvres)))]
        cat, load = dep.ego.sample(rng)
        self.grade_episode_pct = grade = _uniform(rng, dep.grade_pct)
        self.flow_vph = _uniform(rng, dep.flow_vph)
        wait = float(rng.uniform(*dep.signal_wait_s))
        self.signal = SignalTiming(wait) if dep.control == "signal" else None
        self._yellow_done = False
        self._network.maxaccel_grade = road_grade(self._network, grade)  # type: ignore[attr-defined]
        self.road = Road(network=self._network, np_random=self.np_random,
                         record_history=self.config["show_trajectories"])
        ego_front_m = self._make_queue(rng)
        self._make_ego(self._routes[manoeuvre], cat, load, ego_front_m)
        self.lanes = [[], []]
        self.contexts = [LaneContext(0), LaneContext(1)]
        self._arrivals = ArrivalProcess(rng, dep.mix, dep.traffic_speed_mps, self.flow_vph, TrafficParams(),
                                        dep.inattentive_share, self._add_priority)
        for k in range(len(self.lanes)):
            self._arrivals.populate(k)
        self.metrics = EpisodeMetrics()
        self._crashed_traffic: set[int] = set()
        self._tally = None

    def _make_queue(self, rng: np.random.Generator) -> float:
        """The queue ahead of the ego (the fast env's build); returns the ego's front route coordinate [m]."""
        dep = self.active
        route = self._routes["straight"]
        grade = self._network.maxaccel_grade  # type: ignore[attr-defined]
        self.queue = []
        front = 0.0
        for _ in range(dep.queue_length):
            cat, load = dep.mix.sample(rng)
            qv = QueueVehicle(self.road, route.point(front - 0.5 * cat.length_m), 0.0, 0.0)
            qv.setup_route(route, cat, load, self._bound(cat, load, dep.traffic_mode), front - 0.5 * cat.length_m,
                           STOCK_TRAFFIC_ACC_MPS2, QUEUE_COLOUR)
            qv.desired_speed_mps = dep.traffic_speed_mps
            qv.clear_times_s = tuple(
                math.inf if qv.areas[k] is None else clearing_time_s(
                    route, grade, qv.bound, STOCK_TRAFFIC_ACC_MPS2, qv.s_m, qv.out_of_lane_m(k), qv.idm_free_mps2)
                for k in range(2))
            self.queue.append(qv)
            self.road.vehicles.append(qv)
            front -= cat.length_m + cat.idm.jam_gap_m
        return front

    def _make_ego(self, route: Route, cat: VehicleCategory, load_kg: float, front_m: float) -> None:
        """The ego at rest with its front bumper at route coordinate ``front_m`` [m]; its clearing times from
        the stop line at full throttle (``ego_clear_time_s``) and its red-light entry."""
        mode = self.active.mode
        bound = self._bound(cat, load_kg, mode)
        s_m = front_m - 0.5 * cat.length_m
        ego = self.action_type.vehicle_class(self.road, route.point(s_m), 0.0, 0.0)
        ego.setup_route(route, cat, load_kg, bound, s_m, STOCK_EGO_ACC_MPS2, ego_colour())
        grade = self._network.maxaccel_grade  # type: ignore[attr-defined]
        at_line = -0.5 * cat.length_m
        self.ego_clear_time_s = tuple(
            math.inf if ego.areas[k] is None else clearing_time_s(route, grade, bound, STOCK_EGO_ACC_MPS2, at_line,
                                                                  ego.out_of_lane_m(k), lambda v: math.inf)
            for k in range(2))
        self._start_front_m = ego.front_m
        self._red_entry_s_m = min((a.route_in_m for a in ego.areas if a is not None), default=math.inf)
        self.controlled_vehicles = [ego]
        self.road.vehicles.insert(0, ego)

    def _add_priority(self, lane: int, s_m: float, v_mps: float, arrival: Arrival) -> None:
        """A priority vehicle of ``arrival`` on ``lane`` with its centre at lane coordinate ``s_m`` [m]."""
        dep = self.active
        x = s_m - 0.5 * MAJOR_LENGTH_M if lane == 0 else 0.5 * MAJOR_LENGTH_M - s_m
        vehicle = PriorityVehicle(self.road, [x, MAJOR_Y_M[lane]], 0.0 if lane == 0 else math.pi, v_mps)
        cat = arrival.category
        vehicle.setup(self.contexts[lane], cat, arrival.load_kg, self._bound(cat, arrival.load_kg, dep.traffic_mode),
                      arrival.desired_speed_mps, arrival.reaction_time_s, arrival.inattentive)
        self.lanes[lane].append(vehicle)
        self.road.vehicles.append(vehicle)

    # ---------------------------------------------------------------- stepping
    @property
    def ego(self) -> Any:
        """The controlled vehicle (a route vehicle of :mod:`envs.highway_departure.vehicles`)."""
        return self.controlled_vehicles[0]

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """highway-env's step, once the action is known to lie in the action space (:mod:`envs.action_check`)."""
        if self.road is None or not self.controlled_vehicles:
            raise RuntimeError("call reset() before step()")
        check_action(self.action_space, action)
        return super().step(action)  # type: ignore[no-any-return]

    def _simulate(self, action: Any = None) -> None:
        """highway-env's frames of one policy period, with the departure bookkeeping of each frame; stops early
        once the episode has ended."""
        dep = self.active
        frames = dep.sim_hz // dep.policy_hz
        dt = 1.0 / dep.sim_hz
        tally = StepTally(start_front_m=self.ego.front_m, episode_max_before_mps2=self.metrics.max_imposed_decel_mps2)
        for frame in range(frames):
            if action is not None and not self.config["manual_control"] and self.steps % frames == 0:
                self.action_type.act(action)
            self._frame_start()
            a_prev = float(self.ego.applied_acceleration_mps2)
            self.road.act()
            self.road.step(dt)
            self.steps += 1
            self._frame_end(tally, a_prev, dt)
            if self.metrics.ended:
                break
            if frame < frames - 1:
                self._automatic_rendering()
        self.metrics.max_imposed_decel_mps2 = max(self.metrics.max_imposed_decel_mps2, tally.max_imposed_decel_mps2)
        self.metrics.accel_variation_mps2 += tally.accel_variation_mps2
        self.enable_auto_render = False
        self._tally = tally

    def minor_green(self) -> bool:
        """The minor approach may go (always at a stop sign)."""
        return self.signal is None or self.signal.minor_green(self.t_s)

    def _frame_start(self) -> None:
        """Before the vehicles act: the signal's stop line, each lane's obstacles and leaders, the queue's rule."""
        stop_line = False
        if self.signal is not None and self.signal.major_must_stop(self.t_s):
            stop_line = True
            if not self._yellow_done:  # at yellow onset a driver who cannot stop comfortably runs it
                for lane in self.lanes:
                    for v in lane:
                        d = MAJOR_STOP_S_M - v.front_m
                        v.go = d < 0.0 or d < float(v.speed) ** 2 / (2.0 * YELLOW_STOP_DECEL_MPS2)
                self._yellow_done = True
        for k, ctx in enumerate(self.contexts):
            ctx.t_s, ctx.stop_line = self.t_s, stop_line
            ctx.obstacles = self._obstacles(k)
            lane_order(self.lanes[k])
        self._queue_rule()

    def _obstacles(self, lane: int) -> list[Obstacle]:
        """The minor-road vehicles major lane ``lane`` reacts to: committed queue vehicles, then the ego."""
        out = [ob for qv in self.queue if (ob := qv.obstacle(lane, self.t_s)) is not None]
        ob = self.ego.obstacle(lane, self.t_s)
        if ob is not None:
            ob.is_ego = True
            out.append(ob)
        return out

    def _queue_rule(self) -> None:
        """Leaders of the queue; the first vehicle at the line departs when green and every lane it conflicts with
        is free with a lag above its clearing time + the margin (the fast env's rule)."""
        leader: QueueVehicle | None = None
        for qv in self.queue:
            qv.leader = leader
            at_line = qv.front_m >= -AT_LINE_M and float(qv.speed) < AT_REST_MPS
            if not qv.departed and leader is None and at_line and self.minor_green():
                qv.departed = self._gap_accepted(qv)
            leader = qv

    def _gap_accepted(self, qv: QueueVehicle) -> bool:
        for k, area in enumerate(qv.areas):
            if area is None:
                continue
            lag, occ, _ = lag_s(self.lanes[k], area.entry_s_m, area.exit_s_m)
            if occ or lag < qv.clear_times_s[k] + QUEUE_GAP_MARGIN_S:
                return False
        return True

    def _frame_end(self, tally: StepTally, a_prev: float, dt: float) -> None:
        """After the vehicles moved: imposed braking, the ego's jerk, the clock, arrivals, crashes, events."""
        m = self.metrics
        imposed = max((v.imposed_decel_mps2 for lane in self.lanes for v in lane), default=0.0)
        tally.max_imposed_decel_mps2 = max(tally.max_imposed_decel_mps2, imposed)
        m.record_braking(imposed)
        a = float(self.ego.applied_acceleration_mps2)
        tally.accel_variation_mps2 += abs(a - a_prev)
        tally.elapsed_s += dt
        m.jerk_sq_sum += ((a - a_prev) / dt) ** 2
        m.frames += 1
        self.t_s = m.frames / self.active.sim_hz
        self._drop_leaving()
        for k, lane in enumerate(self.lanes):
            self._arrivals.spawn(k, lane, self.t_s)
        m.crashed = m.crashed or bool(self.ego.crashed)
        partners = {id(v) for v in self.ego.crash_partners}
        for v in self.road.vehicles:
            if v is not self.ego and v.crashed and id(v) not in self._crashed_traffic and id(v) not in partners:
                self._crashed_traffic.add(id(v))
                m.traffic_crashes += 1
        self._update_events()

    def _drop_leaving(self) -> None:
        """Remove the priority vehicles whose rear left the lane and the queue vehicles far past their exit."""
        for k, lane in enumerate(self.lanes):
            gone = [v for v in lane if v.rear_m > MAJOR_LENGTH_M]
            if gone:
                self.lanes[k] = [v for v in lane if v.rear_m <= MAJOR_LENGTH_M]
                for v in gone:
                    self.road.vehicles.remove(v)
        while self.queue and self.queue[0].rear_m > self.queue[0].path.s_exit_m + GONE_BEYOND_EXIT_M:
            self.road.vehicles.remove(self.queue.pop(0))

    def _update_events(self) -> None:
        """PET, lags and the commitment (the fast env's definitions), red light, clearing, arrival."""
        ego, m = self.ego, self.metrics
        lags = []
        for k, area in enumerate(ego.areas):
            if area is None:
                lags.append(math.inf)
                continue
            lag, occ, _ = lag_s(self.lanes[k], area.entry_s_m, area.exit_s_m)
            m.pet[k].update(self.t_s, ego.s_m >= area.route_in_m, ego.s_m >= ego.out_of_lane_m(k), occ)
            lags.append(lag)
        m.lags_s = tuple(lags)
        if ego.front_m >= COMMIT_BEYOND_STOP_LINE_M:
            m.record_commitment(m.lags_s, self.ego_clear_time_s)
        if not self.minor_green() and ego.s_m >= self._red_entry_s_m:
            m.red_light_violation = True
        if math.isnan(m.time_to_clear_s) and ego.rear_m >= ego.path.s_clear_m:
            m.time_to_clear_s = self.t_s
        if ego.front_m >= ego.path.s_exit_m:
            m.arrived = True

    def _reward(self, action: Any) -> float:
        ego, tally = self.ego, self._tally
        assert tally is not None
        exit_m = ego.path.s_exit_m
        return step_reward(self.active.reward, tally, min(ego.front_m, exit_m) - tally.start_front_m,
                           exit_m - self._start_front_m, self.metrics)

    def _is_terminated(self) -> bool:
        """A crash, a red-light violation or the arrival."""
        return bool(self.metrics.ended)

    def _is_truncated(self) -> bool:
        """``duration_s`` has elapsed without termination."""
        return not self.metrics.ended and self.t_s >= self.active.duration_s - 1e-9

    # ---------------------------------------------------------------- outputs
    def visibility(self) -> list[NDArray[np.bool_]] | None:
        """Per lane, which priority vehicles the ego's driver sees past the ``occlusion`` buildings, from its eye
        2.4 m behind the front bumper (None without ``occlusion``: all)."""
        occlusion = self.active.occlusion
        if occlusion is None or not self.controlled_vehicles:
            return None
        ego = self.ego
        eye = ego.path.point(ego.front_m - DRIVER_EYE_BEHIND_FRONT_M)
        return [visible(lane, k, occlusion, float(eye[0]), -float(eye[1])) for k, lane in enumerate(self.lanes)]

    def _conflict_state(self, visible_: list[NDArray[np.bool_]] | None) -> dict[str, Any]:
        """Per major lane: ``lag_s``, ``lag_visible_s``, ``conflict_occupied``, ``lag_inattentive``."""
        lags, seen, occ, inattentive = [], [], [], []
        for k, area in enumerate(self.ego.areas):
            lane = self.lanes[k]
            lag, o, i = (math.inf, False, -1) if area is None else lag_s(lane, area.entry_s_m, area.exit_s_m)
            if visible_ is not None and area is not None:
                seen.append(lag_s(lane, area.entry_s_m, area.exit_s_m, visible_[k])[0])
            else:
                seen.append(lag)
            lags.append(lag)
            occ.append(bool(o))
            inattentive.append(bool(i >= 0 and lane[i].inattentive))
        return {"lag_s": tuple(lags), "lag_visible_s": tuple(seen), "conflict_occupied": tuple(occ),
                "lag_inattentive": tuple(inattentive)}

    def _info(self, obs: Any, action: Any = None) -> dict[str, Any]:
        ego, dep = self.ego, self.active
        vis = self.visibility()
        leader = self.queue[-1] if self.queue else None
        cmd, a = float(ego.raw_command_mps2), float(ego.applied_acceleration_mps2)
        tol = AT_BOUND_TOL_MPS2
        at_bound = (cmd > ego.a_max_mps2 + tol and a >= ego.a_max_mps2 - tol) or (
            cmd < ego.a_min_mps2 - tol and a <= ego.a_min_mps2 + tol)
        return {
            "speed": float(ego.speed), "action": copy.deepcopy(action),  # highway-env's keys; the caller keeps its own
            "accel_at_bound": bool(at_bound) and self.metrics.frames > 0,
            "applied_acceleration_mps2": a, "command_acceleration_mps2": cmd,
            "a_max_mps2": float(ego.a_max_mps2), "a_min_mps2": float(ego.a_min_mps2), "speed_mps": float(ego.speed),
            "grade_pct": float(ego.grade_pct), "ego_category": ego.category.name, "ego_load_kg": float(ego.load_kg),
            "manoeuvre": ego.path.manoeuvre, "acceleration_limits": dep.mode,
            "traffic_acceleration_limits": dep.traffic_mode, "acceleration_model": dep.model,
            "surface_mu": float(dep.surface_mu), "signal_green": bool(self.minor_green()),
            **self._conflict_state(vis),
            "visible_vehicles": (tuple(len(lane) for lane in self.lanes) if vis is None
                                 else tuple(int(np.count_nonzero(v)) for v in vis)),
            "ego_clear_time_s": self.ego_clear_time_s,
            "leader_gap_m": math.inf if leader is None else float(leader.rear_m - ego.front_m),
            "ego_front_m": float(ego.front_m),
            **self.metrics.info(self.t_s),
        }

    def render(self) -> np.ndarray | None:  # type: ignore[override]
        """highway-env's viewer (``human`` window or ``rgb_array`` image), with the grade overlay and a legend."""
        if self.render_mode is None:
            return super().render()  # type: ignore[no-any-return]
        from highway_env.envs.common.graphics import EnvViewer

        from envs.grade import draw_grade_overlay
        from envs.highway_render import draw_legend

        viewer: Any = getattr(self, "viewer", None)
        if viewer is None:
            viewer = self.viewer = EnvViewer(self)
        self.enable_auto_render = True
        viewer.display()
        draw_grade_overlay(viewer.sim_surface, self.road)
        draw_legend(viewer.sim_surface, f"ego {self.ego.category.name}", categories=True)
        if not viewer.offscreen:
            import pygame

            viewer.screen.blit(viewer.sim_surface, (0, 0))
            pygame.display.flip()
            viewer.handle_events()
        if self.render_mode == "rgb_array":
            return viewer.get_image()  # type: ignore[no-any-return]
        return None


def _same(a: Any, b: Any) -> bool:
    """``a == b`` for config values (False where the comparison is not a plain bool, e.g. numpy arrays)."""
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    """Uniform on [low, high]; ``low`` without a random number when the range is a point."""
    lo, hi = bounds
    return float(rng.uniform(lo, hi)) if lo < hi else lo
