"""Config of ``maxaccel/IntersectionDeparture-v0``: defaults, reward weights and validated settings.

:func:`DepartureSettings.parse` checks every key of :data:`DEFAULT_CONFIG` (ConfigError naming the
key) and that every category with realistic limits (the ego in realistic ``acceleration_limits``, the
traffic and the queue in realistic ``traffic_acceleration_limits``) has its loads and grades inside
the fitted domain of its coefficient file (:mod:`envs.bounds`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

from dynamics.errors import ConfigError
from envs.accel_limits import DEFAULT_MODEL, LimitsRegistry, check_model
from envs.bounds import FittedUse, check_fitted_domains, check_mode, check_surface_mu, traffic_mode
from envs.categories import (
    CATEGORIES,
    DEFAULT_SURFACE_MU,
    G_MPS2,
    CategoryChoice,
    Fleet,
    VehicleCategory,
    parse_ego_choice,
    parse_traffic_mix,
)
from envs.checks import boolean, choice, integer, interval, known_keys, real, show
from envs.departure.actions import DEPARTURE_ACTION, ActionSpec, check_action_type
from envs.departure.actions import DISCRETE_LEVELS as DISCRETE_LEVELS
from envs.departure.kinematics import DEPARTURE_OBSERVATION, KinematicsSpec, parse_observation
from envs.departure.observation import EGO_FEATURES, FEATURE_PRESETS, parse_features
from envs.departure.road import (
    APPROACH_LENGTH_M,
    MAJOR_HALF_LENGTH_M,
    MANOEUVRES,
    MINOR_HALF_WIDTH_M,
    Occlusion,
    SignalTiming,
)
from envs.departure.traffic import TrafficParams
from envs.grade import GRADE_RANGE_PCT
from envs.user_categories import parse_categories

#: stock-mode ego bound and default nominal range [m/s²]: highway-env 1.12.1 ContinuousAction
#: ``acceleration_range`` default (-5, 5) (envs/common/action.py)
STOCK_EGO_ACC_MPS2 = 5.0
#: highest accepted traffic flow per lane [veh/h]: the HCM base saturation flow
MAX_FLOW_VPH = 1800.0
#: accepted priority desired speeds [m/s]: design range of the scene (3 m/s: crawling; 30 m/s =
#: 108 km/h, above rural two-lane limits); engineering bound
TRAFFIC_SPEED_RANGE_MPS = (3.0, 30.0)
#: accepted queue lengths [vehicles]: design range (the approach holds four vehicles ahead of the ego)
QUEUE_LENGTH_RANGE = (0, 4)
#: accepted numbers of observed vehicles per lane: design range of the observation
VEHICLES_PER_LANE_RANGE = (1, 8)
#: bounds of ``nominal_acceleration_range_mps2`` [m/s²]: engineering bound, 2 g either way (no road
#: vehicle accelerates or brakes harder)
NOMINAL_RANGE_BOUNDS_MPS2 = (-2.0 * G_MPS2, 2.0 * G_MPS2)
#: accepted simulation frequencies [Hz]; the policy frequency is 1 Hz .. the simulation frequency and
#: divides it. Engineering bound: 100 Hz (10 ms frames) resolves every dynamics of the scene, and a policy
#: step then costs at most 100 frames (about 0.1 s)
SIMULATION_FREQUENCY_RANGE_HZ = (1, 100)
#: longest accepted episode and signal wait [s]: engineering bound, one hour (a departure takes seconds)
MAX_DURATION_S = 3600.0
#: largest accepted |reward weight|: engineering bound; the default weights are at most 5, and beyond
#: 10^3 one term swamps every other and value targets lose precision
MAX_REWARD_WEIGHT = 1e3
#: sub-keys of ``occlusion``, both required
OCCLUSION_KEYS = ("corner_lateral_m", "corner_setback_m")
#: largest accepted ``occlusion.corner_lateral_m`` [m]: the simulated half length of the major road (a corner
#: farther out lies outside the scene) — engineering bound
OCCLUSION_LATERAL_MAX_M = MAJOR_HALF_LENGTH_M
#: largest accepted ``occlusion.corner_setback_m`` [m]: the simulated approach behind the stop line —
#: engineering bound
OCCLUSION_SETBACK_MAX_M = APPROACH_LENGTH_M
#: accepted ``reward.jerk_variation_cap_mps2`` [m/s²]: engineering bound, above any episode's variation at
#: the accepted frequencies would need more than an hour of bang-bang control; 0 switches the jerk term off
JERK_VARIATION_CAP_RANGE_MPS2 = (0.0, 1e5)
#: accepted ``reward.imposed_decel_threshold_mps2`` [m/s²]: from 0 up to the car brake capability
#: (8 m/s², envs.categories)
IMPOSED_DECEL_THRESHOLD_RANGE_MPS2 = (0.0, 8.0)


@dataclass(frozen=True)
class RewardWeights:
    """Reward weights (signed: a negative weight is a penalty); the terms: the env docstring and docs/envs.md.

    Reward: every term is charged per second of simulated time or once per event, so
    the return of a trajectory does not depend on ``simulation_frequency`` or ``policy_frequency``.
    A crash is worse than any successful episode (:meth:`crash_margin` > 0, checked when the config is
    parsed, ConfigError naming ``reward.collision`` otherwise). With every weight at its sign below: a
    success returns at least ``progress + arrival + time x T + jerk x jerk_variation_cap_mps2 +
    imposed_decel x (8 m/s² - threshold) + hard_braking`` (T = ``duration_s``), a crash at most
    ``progress + collision``; 8 m/s²: the hardest braking bound of the traffic (a car's, envs.categories).
    The jerk term is capped so that the bound does not grow with the policy steps. With the defaults at
    T = 30 s: 1 + 1 - 1.5 - 1 - 2.3 - 1 = -3.8 > -9; at the hard split's T = 60 s: -5.3; the defaults hold
    up to T = 134 s."""

    progress: float = 1.0  #: x (route distance driven / distance from start to exit): sums to 1 on arrival [-]
    arrival: float = 1.0  #: once, on arrival at the configured exit [-]
    #: once, on a crash or a red-light violation [-]: below the bound of the class docstring for episodes up to
    #: 134 s (every official split), so a crash is worse than any success — design choice (highway-env's
    #: collision_reward is -1 with rewards in [0, 1])
    collision: float = -10.0
    time: float = -0.05  #: per second of simulated time [1/s]: -1.5 over a 30 s timeout — ESTIMATE (design choice)
    #: x the total variation of the ego's applied acceleration, Σ |Δa| = ∫ |jerk| dt [1/(m/s²)]: a smooth
    #: departure (0 -> a_max -> cruise, ~6 m/s²) costs ~0.01, a uniform-random policy ~0.3 — ESTIMATE (design
    #: choice; the integral of |jerk| instead of jerk² because Σ j² dt grows with the simulation frequency)
    jerk: float = -2.0e-3
    #: the episode's Σ |Δa| beyond which the jerk term charges nothing more [m/s²]: ~3x a uniform-random
    #: policy's ~150 m/s² over 30 s, far above any departure worth the name (~6 m/s²), so it binds only on
    #: bang-bang control and bounds the jerk term by jerk x cap = -1.0 whatever the frequencies — design choice
    jerk_variation_cap_mps2: float = 500.0
    #: x (d_max - threshold)+ over the episode [1/(m/s²)], d_max the largest deceleration the ego imposed on
    #: a priority vehicle, charged as d_max grows: -2.3 for a forced 8 m/s² stop — design choice
    imposed_decel: float = -0.5
    #: once, when d_max first exceeds the threshold [-]: a hard braking ends a safe success — design choice
    hard_braking: float = -1.0
    #: deceleration of a priority vehicle that counts as imposed [m/s²]: 3.4 m/s², the comfortable
    #: deceleration of AASHTO's stopping-sight-distance model (Green Book 2018, §3.2.2); the hard-braking
    #: threshold of the safety metrics (envs.departure.metrics.HARD_BRAKING_MPS2)
    imposed_decel_threshold_mps2: float = 3.4

    def crash_margin(self, duration_s: float) -> float:
        """The lowest return of a successful episode minus the highest return of a crash [-] (> 0: every
        crash is worse than every success), over episodes of ``duration_s`` [s] at any frequencies.

        Each term is a weight times a quantity in [0, Q]: time T, the capped variation of the applied
        acceleration ``jerk_variation_cap_mps2``, the imposed excess (8 m/s² - threshold), the hard-braking
        event 1; progress sums to 1 on arrival and to at most 1 before a crash."""
        worst_brake_mps2 = max(c.brake_decel_mps2 for c in CATEGORIES.values())
        spans = ((self.time, duration_s), (self.jerk, self.jerk_variation_cap_mps2),
                 (self.imposed_decel, max(0.0, worst_brake_mps2 - self.imposed_decel_threshold_mps2)),
                 (self.hard_braking, 1.0))
        success_low = self.progress + self.arrival + sum(min(w * q, 0.0) for w, q in spans)
        crash_high = self.collision + max(self.progress, 0.0) + sum(max(w * q, 0.0) for w, q in spans)
        return success_low - crash_high


_REWARD_KEYS = tuple(f.name for f in fields(RewardWeights))

DEFAULT_CONFIG: dict[str, Any] = {
    "acceleration_limits": "realistic",
    # traffic limits: the priority traffic's and the queue's mode; "same" follows
    # acceleration_limits, "stock" | "realistic" fixes it whatever the ego's mode
    "traffic_acceleration_limits": "same",
    "acceleration_model": DEFAULT_MODEL,
    "control": "stop_sign",
    # the action: "DepartureAction" (the env's own: action_type, action_mapping, nominal_acceleration_range_mps2)
    # or highway-env's ContinuousAction, DiscreteAction, DiscreteMetaAction (envs.departure.actions)
    "action": {"type": DEPARTURE_ACTION},
    "action_type": "continuous",
    "action_mapping": "nominal",
    "nominal_acceleration_range_mps2": [-STOCK_EGO_ACC_MPS2, STOCK_EGO_ACC_MPS2],
    "manoeuvre": "straight",
    "ego_category": "V1",
    "ego_load_kg": [0.0, 300.0],
    # +-4 %: a moderate grade, below common urban/rural design maxima of 6-8 % — ESTIMATE
    "grade_pct": [-4.0, 4.0],
    # 400 veh/h per direction: a moderate two-lane load (HCM capacity ~1700 pc/h/ln) — ESTIMATE
    "traffic_flow_vph": 400.0,
    "traffic_mix": {"V1": 0.55, "V2": 0.35, "V3": 0.10},
    "traffic_speed_mps": TrafficParams().desired_speed_mps,
    "queue_length": 0,
    # the observation: "DepartureObservation" (the env's own vector: observation_features, vehicles_per_lane) or
    # highway-env's Kinematics (envs.departure.kinematics)
    "observation": {"type": DEPARTURE_OBSERVATION},
    # observation: the "onboard" preset, what the driver knows; "privileged" adds a_max
    "observation_features": "onboard",
    "vehicles_per_lane": 3,
    "reward": {k: getattr(RewardWeights(), k) for k in _REWARD_KEYS},
    "duration_s": 30.0,  # ESTIMATE: ~4x the clearing time of a loaded truck on an upgrade
    "signal_wait_s": [6.0, 15.0],  # ESTIMATE (>= yellow 3.5 s + all-red 2 s)
    "simulation_frequency": 10,  # Hz, design choice (speed; highway-env intersection uses 15)
    "policy_frequency": 2,  # Hz, design choice
    "surface_mu": DEFAULT_SURFACE_MU,
    "limits_files": {},
    # vehicles of your own (envs.user_categories): {"MYVAN": {"limits_file": ..., "length_m": ..., ...}}
    "categories": {},
    # probability [0, 1] that a priority driver is inattentive: reacts to minor-road actors after 1.5-2.5 s
    # instead of 0.7-1.5 s and brakes for them at most 3.4 m/s² (envs.departure.traffic); 0: all attentive
    "inattentive_share": 0.0,
    # sight obstruction at the minor approach (envs.departure.road.Occlusion): None (clear sight) or
    # {"corner_lateral_m": from the minor road's centreline, "corner_setback_m": from the major road's near edge}
    "occlusion": None,
    # an official benchmark split (envs.departure.splits): None | "easy" | "standard" | "hard"; its settings
    # apply underneath the keys given explicitly
    "split": None,
}
#: config keys that change the spaces: not accepted by set_conditions (``configure`` and ``config.update`` take them
#: at the single env's next reset, which rebuilds its spaces)
SPACE_KEYS = ("observation", "action", "action_type", "observation_features", "vehicles_per_lane")
#: ``ContinuousAction`` / ``DiscreteAction`` keys this env refuses (highway-env accepts them): the speed clip of
#: ``speed_range`` is not modelled, and ``steering_range`` has no effect (steering follows the route)
UNSUPPORTED_ACTION_KEYS = ("speed_range", "steering_range")


@dataclass(frozen=True)
class DepartureSettings:
    """Validated config of one :class:`envs.departure.env.IntersectionDepartureEnv` (see :meth:`parse`)."""

    mode: str  #: ``acceleration_limits``: the ego's limits
    #: ``traffic_acceleration_limits`` resolved: the priority traffic's and the queue's limits, "stock" | "realistic"
    traffic_mode: str
    model: str  #: ``acceleration_model``, the model of ``registry``
    control: str  #: "stop_sign" or "signal"
    action_type: str  #: "continuous" or "discrete"
    action_mapping: str  #: "nominal" or "feasible"
    nominal_lo_mps2: float  #: nominal map of u = -1 [m/s²]
    nominal_hi_mps2: float  #: nominal map of u = +1 [m/s²]
    manoeuvres: tuple[str, ...]  #: drawn uniformly per episode
    ego: CategoryChoice
    grade_pct: tuple[float, float]  #: uniform range of the episode grade [%]
    flow_vph: tuple[float, float]  #: uniform range of the episode flow per lane [veh/h]
    mix: CategoryChoice  #: priority traffic and queue
    traffic_speed_mps: float  #: priority desired speed [m/s]
    queue_length: int
    features: tuple[str, ...]  #: enabled ego observation features
    vehicles_per_lane: int  #: observed priority vehicles per lane
    reward: RewardWeights
    duration_s: float  #: truncation time [s]
    signal_wait_s: tuple[float, float]  #: uniform range of the time to green [s]
    sim_hz: int  #: simulation frequency [Hz]
    policy_hz: int  #: policy frequency [Hz]
    surface_mu: float  #: peak tyre-road friction coefficient [-]
    inattentive_share: float  #: probability that a priority driver is inattentive [-]
    occlusion: Occlusion | None  #: the buildings at the minor approach (None: clear sight)
    fleet: Fleet  #: the categories of ``ego`` and ``mix``: V1-V3 and config ``categories``
    #: ``observation``: highway-env's Kinematics (None: the env's own vector, ``features``, ``vehicles_per_lane``)
    kinematics: KinematicsSpec | None
    action: ActionSpec  #: ``action`` with ``action_type``, ``action_mapping``, the nominal range

    @staticmethod
    def parse(config: Mapping[str, Any], registry: LimitsRegistry,
              explicit: Mapping[str, Any] | None = None) -> DepartureSettings:
        """Validate ``config`` (all keys of :data:`DEFAULT_CONFIG`); ConfigError naming the first bad key.

        ``registry``: the limits of ``config`` (:func:`make_registry`, which checks ``acceleration_model``);
        ``explicit``: the keys given by the user (a key of the env's own observation or action alongside a
        highway-env type is refused, :mod:`envs.departure.actions`)."""
        check_config_keys(config)
        explicit = {} if explicit is None else explicit
        mode = check_mode(config["acceleration_limits"])
        traffic = traffic_mode(config["traffic_acceleration_limits"], mode)
        control = choice("control", config["control"], ("stop_sign", "signal"))
        action_type = choice("action_type", config["action_type"], ("continuous", "discrete"))
        action_mapping = choice("action_mapping", config["action_mapping"], ("nominal", "feasible"))
        nominal_lo, nominal_hi = _nominal_range(config["nominal_acceleration_range_mps2"])
        manoeuvres = _manoeuvres(config["manoeuvre"])
        ego = parse_ego_choice(config["ego_category"], config["ego_load_kg"],
                               _fitted_high(registry) if mode == "realistic" else None, registry.fleet)
        grade = interval("grade_pct", config["grade_pct"], *GRADE_RANGE_PCT, "%", scalar=True)
        flow = interval("traffic_flow_vph", config["traffic_flow_vph"], 0.0, MAX_FLOW_VPH, "veh/h", scalar=True)
        mix = parse_traffic_mix(config["traffic_mix"], registry.fleet)
        speed = real("traffic_speed_mps", config["traffic_speed_mps"], *TRAFFIC_SPEED_RANGE_MPS, "m/s")
        queue = integer("queue_length", config["queue_length"], *QUEUE_LENGTH_RANGE)
        features = _features(config["observation_features"])
        vehicles_per_lane = integer("vehicles_per_lane", config["vehicles_per_lane"], *VEHICLES_PER_LANE_RANGE)
        reward = _reward(config["reward"])
        duration, sim_hz, policy_hz = _timing(config)
        _check_crash_worst(reward, duration)
        wait = _signal_wait(config["signal_wait_s"])
        mu = check_surface_mu(config["surface_mu"])
        inattentive = real("inattentive_share", config["inattentive_share"], 0.0, 1.0)
        occlusion = _occlusion(config["occlusion"])
        kinematics = parse_observation(config["observation"], explicit)
        action = ActionSpec.of(_action(config["action"], explicit), action_type, action_mapping,
                               (nominal_lo, nominal_hi))
        out = DepartureSettings(
            mode=mode, traffic_mode=traffic, model=registry.model, control=control, action_type=action_type,
            action_mapping=action_mapping,
            nominal_lo_mps2=nominal_lo, nominal_hi_mps2=nominal_hi, manoeuvres=manoeuvres, ego=ego,
            grade_pct=grade, flow_vph=flow, mix=mix, traffic_speed_mps=speed, queue_length=queue,
            features=features, vehicles_per_lane=vehicles_per_lane, reward=reward, duration_s=duration,
            signal_wait_s=wait, sim_hz=sim_hz, policy_hz=policy_hz, surface_mu=mu,
            inattentive_share=inattentive, occlusion=occlusion, kinematics=kinematics, action=action,
            fleet=registry.fleet,
        )
        if "realistic" in (mode, traffic):
            check_fitted_domains(registry, out.fitted_uses(), "grade_pct", mu)
        return out

    def fitted_uses(self) -> list[FittedUse]:
        """Every category with realistic limits the ego, the traffic and the queue can draw, with its loads
        and grades (the ego's if ``mode``, the traffic's and queue's if ``traffic_mode`` is "realistic").

        Priority traffic drives the level major road; the ego and queue vehicles the graded approach."""
        mix_grades = self.grade_pct if self.queue_length > 0 else (0.0, 0.0)
        ego = self.ego.drawable() if self.mode == "realistic" else ()
        mix = self.mix.drawable() if self.traffic_mode == "realistic" else ()
        return [FittedUse("ego_load_kg", cat, load, self.grade_pct) for cat, load in ego] + [
            FittedUse(f"traffic_mix.{cat.name}", cat, load, mix_grades) for cat, load in mix]


def make_registry(config: Mapping[str, Any]) -> LimitsRegistry:
    """The limits of ``config``: its ``limits_files`` and the files of its ``categories`` under its
    ``acceleration_model`` (ConfigError naming the key)."""
    return LimitsRegistry(config["limits_files"], check_model(config["acceleration_model"]),
                          parse_categories(config["categories"]))


def _fitted_high(registry: LimitsRegistry) -> Callable[[VehicleCategory], float]:
    """The top of a category's fitted load domain in ``registry`` [kg] (``ego_load_kg: "random"``, realistic)."""
    return lambda cat: float(registry.limits(cat.limits_key).domain("load_kg")[1])


def check_config_keys(config: Any) -> Mapping[str, Any]:
    """``config`` if it is a mapping of known keys (:data:`DEFAULT_CONFIG`); ConfigError otherwise, an unknown key
    with the nearest known one suggested (:func:`envs.checks.known_keys`)."""
    if not isinstance(config, Mapping):
        raise ConfigError("config", f"must be a mapping of config keys, got {show(config)}")
    return known_keys("", config, DEFAULT_CONFIG)


def _action(value: Any, explicit: Mapping[str, Any]) -> dict[str, Any]:
    """Config ``action`` (:func:`envs.departure.actions.check_action_type`), without the keys this env does not
    model (:data:`UNSUPPORTED_ACTION_KEYS`)."""
    spec = check_action_type(value, explicit)
    for key in UNSUPPORTED_ACTION_KEYS:
        if spec.get(key) is not None:
            raise ConfigError(f"action.{key}", "is not modelled in this env (the ego follows its route, bounded by its "
                                               "limits); leave it out")
    return spec


def _nominal_range(value: Any) -> tuple[float, float]:
    lo, hi = interval("nominal_acceleration_range_mps2", value, *NOMINAL_RANGE_BOUNDS_MPS2, "m/s²")
    if not lo < 0.0 < hi:
        raise ConfigError("nominal_acceleration_range_mps2", "needs low < 0 < high")
    return lo, hi


def _manoeuvres(value: Any) -> tuple[str, ...]:
    manoeuvre = choice("manoeuvre", value, (*MANOEUVRES, "random"))
    return MANOEUVRES if manoeuvre == "random" else (manoeuvre,)


def _features(spec: Any) -> tuple[str, ...]:
    """``observation_features``: a preset name or switches on top of the "onboard" preset."""
    if isinstance(spec, str):
        return parse_features(choice("observation_features", spec, tuple(FEATURE_PRESETS)))
    if not isinstance(spec, Mapping):
        raise ConfigError("observation_features", f"must be {' or '.join(map(repr, FEATURE_PRESETS))} or a "
                          f"mapping of feature switches, got {show(spec)}")
    spec = known_keys("observation_features", spec, EGO_FEATURES)
    return parse_features({k: boolean(f"observation_features.{k}", v) for k, v in spec.items()})


def _reward(spec: Any) -> RewardWeights:
    spec = known_keys("reward", spec, _REWARD_KEYS)
    ranges = {"imposed_decel_threshold_mps2": IMPOSED_DECEL_THRESHOLD_RANGE_MPS2,
              "jerk_variation_cap_mps2": JERK_VARIATION_CAP_RANGE_MPS2}
    return RewardWeights(**{k: real(f"reward.{k}", v, *ranges.get(k, (-MAX_REWARD_WEIGHT, MAX_REWARD_WEIGHT)))
                            for k, v in spec.items()})


def _check_crash_worst(reward: RewardWeights, duration_s: float) -> None:
    """ConfigError naming ``reward.collision`` unless every crash returns less than every success; when the
    collision weight this needs is below its accepted range, the message names the keys to change instead."""
    margin = reward.crash_margin(duration_s)
    if margin > 0.0:
        return
    bound = reward.collision + margin  # a crash returns less than every success iff collision < bound
    problem = (f"{reward.collision:g} is not below the worst successful return of a {duration_s:g} s episode "
               f"less a crash's other terms, {bound:.4g}, so a crash can return as much as a success")
    if bound <= -MAX_REWARD_WEIGHT:
        raise ConfigError("reward.collision", f"{problem}; no accepted reward.collision (>= {-MAX_REWARD_WEIGHT:g}) "
                          "is, so shorten duration_s or reduce |reward.time| (or |reward.jerk|, "
                          "|reward.imposed_decel|, |reward.hard_braking|)")
    raise ConfigError("reward.collision", f"{problem}; set it below {bound:.4g}")


def _timing(config: Mapping[str, Any]) -> tuple[float, int, int]:
    """(duration [s], simulation frequency [Hz], policy frequency [Hz])."""
    sim_hz = integer("simulation_frequency", config["simulation_frequency"], *SIMULATION_FREQUENCY_RANGE_HZ)
    policy_hz = integer("policy_frequency", config["policy_frequency"], 1, sim_hz)
    if sim_hz % policy_hz:
        raise ConfigError("simulation_frequency", f"{sim_hz} Hz is not a multiple of policy_frequency {policy_hz} Hz")
    duration = real("duration_s", config["duration_s"], 1.0 / policy_hz, MAX_DURATION_S, "s")
    return duration, sim_hz, policy_hz


def _occlusion(spec: Any) -> Occlusion | None:
    """``occlusion``: None, or both corner coordinates [m], each building beside the carriageways."""
    if spec is None:
        return None
    if not isinstance(spec, Mapping):
        raise ConfigError("occlusion", f"must be None or a mapping {{{', '.join(OCCLUSION_KEYS)}}}, got {show(spec)}")
    spec = known_keys("occlusion", spec, OCCLUSION_KEYS)
    for key in OCCLUSION_KEYS:
        if key not in spec:
            raise ConfigError(f"occlusion.{key}", f"missing (occlusion needs {' and '.join(OCCLUSION_KEYS)})")
    lateral = real("occlusion.corner_lateral_m", spec["corner_lateral_m"], 0.0, OCCLUSION_LATERAL_MAX_M, "m")
    if lateral < MINOR_HALF_WIDTH_M:
        raise ConfigError("occlusion.corner_lateral_m", f"{lateral:g} m puts the corner inside the minor road "
                          f"(its edges are {MINOR_HALF_WIDTH_M:g} m from the centreline)")
    setback = real("occlusion.corner_setback_m", spec["corner_setback_m"], 0.0, OCCLUSION_SETBACK_MAX_M, "m")
    return Occlusion(lateral, setback)


def _signal_wait(value: Any) -> tuple[float, float]:
    timing = SignalTiming(0.0)
    return interval("signal_wait_s", value, timing.yellow_s + timing.all_red_s, MAX_DURATION_S, "s", scalar=True)
