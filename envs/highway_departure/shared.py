"""Everything :mod:`envs.highway_departure` takes from the fast departure env :mod:`envs.departure`, in one place.

The highway-env version of the departure task shares the fast env's config schema and validation
(:data:`DEFAULT_CONFIG`, :class:`DepartureSettings`), splits and seed spaces, the definitions of its
episode events, safety metrics and reward (:mod:`envs.departure.metrics`), the layout of its observation, and
the constants of its scene (geometry, signal timing, driver reactions, queue rule), each with its source in the
module that defines it. The simulation itself (vehicles, road, arrivals, collisions) is highway-env's, built in
this package; nothing here runs the fast env.
"""

from __future__ import annotations

from envs.departure.actions import (
    DEFAULT_TARGET_SPEEDS_MPS,
    DEPARTURE_ACTION,
    HIGHWAY_ACTION_TYPES,
    check_action_type,
    refuse_explicit,
)
from envs.departure.config import (
    DEFAULT_CONFIG,
    DISCRETE_LEVELS,
    STOCK_EGO_ACC_MPS2,
    DepartureSettings,
    RewardWeights,
)
from envs.departure.config import make_registry as fast_registry
from envs.departure.kinematics import DEPARTURE_OBSERVATION, OBSERVATION_KEYS
from envs.departure.metrics import (
    HARD_BRAKING_MPS2,
    SEVERE_BRAKING_MPS2,
    EpisodeMetrics,
    StepTally,
    step_reward,
)
from envs.departure.observation import EGO_FEATURES, FEATURE_PRESETS, OBS_BOUND, observation_size
from envs.departure.queue import AT_LINE_M, AT_REST_MPS, GONE_BEYOND_EXIT_M, QUEUE_GAP_MARGIN_S
from envs.departure.road import (
    APPROACH_LENGTH_M,
    CONFLICTS,
    CROSS,
    DRIVER_EYE_BEHIND_FRONT_M,
    EXIT_LENGTH_M,
    LANE_WIDTH_M,
    LANES,
    LEFT_TURN_RADIUS_M,
    MAJOR_HALF_LENGTH_M,
    MAJOR_STOP_OFFSET_M,
    MANOEUVRES,
    MERGE,
    NONE,
    RIGHT_TURN_RADIUS_M,
    STOP_LINE_Y_M,
    YELLOW_STOP_DECEL_MPS2,
    Occlusion,
    SignalTiming,
)
from envs.departure.splits import POLICY_KEYS, SPLITS, draw_training_seed, seed_stream, split_config
from envs.departure.traffic import (
    CATEGORY_INDEX,
    COMMIT_BEYOND_STOP_LINE_M,
    INATTENTIVE_MAX_DECEL_MPS2,
    INATTENTIVE_REACTION_TIME_RANGE_S,
    REACTION_TIME_RANGE_S,
    STOCK_TRAFFIC_ACC_MPS2,
    TrafficParams,
)

#: the fast env's registered id (the cross-check's reference)
FAST_ENV_ID = "maxaccel/IntersectionDeparture-v0"

__all__ = [
    "APPROACH_LENGTH_M", "AT_LINE_M", "AT_REST_MPS", "CATEGORY_INDEX", "COMMIT_BEYOND_STOP_LINE_M", "CONFLICTS",
    "CROSS", "DEFAULT_CONFIG", "DEFAULT_TARGET_SPEEDS_MPS", "DEPARTURE_ACTION", "DEPARTURE_OBSERVATION",
    "DISCRETE_LEVELS", "DRIVER_EYE_BEHIND_FRONT_M", "EGO_FEATURES", "EXIT_LENGTH_M", "FAST_ENV_ID", "FEATURE_PRESETS",
    "GONE_BEYOND_EXIT_M", "HARD_BRAKING_MPS2", "HIGHWAY_ACTION_TYPES", "INATTENTIVE_MAX_DECEL_MPS2",
    "INATTENTIVE_REACTION_TIME_RANGE_S", "LANES", "LANE_WIDTH_M", "LEFT_TURN_RADIUS_M", "MAJOR_HALF_LENGTH_M",
    "MAJOR_STOP_OFFSET_M", "MANOEUVRES", "MERGE", "NONE", "OBSERVATION_KEYS", "OBS_BOUND", "POLICY_KEYS",
    "QUEUE_GAP_MARGIN_S", "REACTION_TIME_RANGE_S", "RIGHT_TURN_RADIUS_M", "SEVERE_BRAKING_MPS2", "SPLITS",
    "STOCK_EGO_ACC_MPS2", "STOCK_TRAFFIC_ACC_MPS2", "STOP_LINE_Y_M", "YELLOW_STOP_DECEL_MPS2", "DepartureSettings",
    "EpisodeMetrics", "Occlusion", "RewardWeights", "SignalTiming", "StepTally", "TrafficParams", "check_action_type",
    "draw_training_seed", "fast_registry", "observation_size", "refuse_explicit", "seed_stream", "split_config",
    "step_reward",
]
