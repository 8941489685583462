"""The batched core of ``maxaccel/IntersectionDeparture-v0``: B episodes stepped at once, one implementation.

:class:`DepartureCore` holds the struct-of-arrays state of B episodes (:mod:`envs.departure.state`) and
the bound tables they use (:mod:`envs.departure.bound_tables`). **Reset** (:meth:`DepartureCore.reset`,
Python): seeds the episode's generator, makes every random draw of the episode in the order of the
scenario (manoeuvre, ego, grade, flow, signal wait, queue, then each lane's arrivals from its own child
generator, drawn ahead as records, :mod:`envs.departure.arrivals`), writes the episode's settings and
vehicles into row ``b`` of the arrays, and runs the compiled placement (:func:`finish_reset`: the lanes'
pre-placement, the queue, the ego and their clearing times, the first observation and info). **Step**
(:meth:`DepartureCore.step`): one call of the compiled :func:`step_batch` for every episode of the batch,
each the frames of one policy period (:func:`frame`: priority lanes, queue, ego, clock, arrivals,
collisions, events), then the reward, termination, observation (the env's own vector,
:mod:`envs.departure.observation`, or highway-env's Kinematics, :mod:`envs.departure.kinematics`, one layout per
batch) and info of each; the level of a step is its action mapped by :mod:`envs.departure.actions`. The
Gymnasium env (:class:`envs.departure.env.IntersectionDepartureEnv`) is a batch of one; the vector env
(:class:`envs.departure.vector.DepartureVectorEnv`) a batch of many. Each episode's computation reads only
its own row, so an episode's trajectory does not depend on the batch it runs in.

The info of every step is a row of numbers (:data:`INFO_FIELDS`, booleans as 0/1, per-lane pairs as two
columns), decoded into the env's info dict (:meth:`DepartureCore.info`) or into arrays
(:meth:`DepartureCore.info_arrays`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from envs.accel_limits import LimitsRegistry
from envs.bounds import VehicleBound
from envs.categories import VehicleCategory
from envs.departure.actions import KP_A_PER_S, MAP_FEASIBLE, MAP_LINEAR, MAP_NOMINAL, ActionSpec
from envs.departure.arrivals import (
    NEED_ROOM,
    PLACED,
    RECORD_CHUNK,
    RECORD_MARGIN,
    PriorityArrivals,
    populate_lane,
    sample_choice,
    spawn_lane,
)
from envs.departure.bound_tables import BoundBank, Descriptor, vehicle_limits
from envs.departure.config import STOCK_EGO_ACC_MPS2, DepartureSettings
from envs.departure.jit import flag, kernel
from envs.departure.kinematics import K_ON, OFF_F, OFF_I, KinematicsSpec, fill_kinematics
from envs.departure.metrics import HARD_BRAKING_MPS2, braking_onsets, pet_update, pet_value, reward_of, short_lag
from envs.departure.observation import OBS_BOUND, feature_codes, fill_observation, observation_size
from envs.departure.queue import draw_queue, place_queue, step_queue
from envs.departure.road import (
    CROSS,
    DRIVER_EYE_BEHIND_FRONT_M,
    MANOEUVRES,
    YELLOW_STOP_DECEL_MPS2,
    Route,
    SignalTiming,
    conflict_areas,
    make_route,
    route_pose,
)
from envs.departure.splits import draw_training_seed, seed_stream
from envs.departure.state import (
    ACC_LAG0,
    ACC_LAG1,
    ACCEL_VAR,
    ACTION_MAP,
    ARRIVED,
    AT_BOUND,
    C_ACC,
    C_DEC,
    C_S0,
    C_T,
    CATS,
    CLEAR0,
    COMMIT_FIELDS,
    COMMITTED,
    CRASHED,
    DT,
    DURATION,
    EGO,
    ENTRY0,
    ENV_F,
    ENV_I,
    EXHAUSTED,
    FPS,
    FRAMES,
    GP,
    GP_MAX,
    GP_N,
    GRADE_EP,
    GREEN_S,
    HARD,
    HASUP,
    INATT,
    JERK_SQ,
    KIND0,
    LAGS0,
    LAST_IMPOSED,
    LN_F,
    LN_I,
    MANOEUVRE,
    MAX_IMPOSED,
    MU,
    NOM_HI,
    NOM_LO,
    NREC,
    OCC,
    OCC_LAT,
    OCC_Y,
    PET_FIELDS,
    PET_SEEN0,
    PV_F,
    PV_I,
    QN,
    QUEUE_SLOTS,
    RA,
    RACC,
    RADIUS,
    RBFILE,
    RBK0,
    RBK1,
    RBKIND,
    RBRAKE,
    RBW,
    RC_F,
    RC_I,
    RCAT,
    RCMD,
    RDEC,
    RED_ENTRY,
    RGRADE,
    RHI,
    RLEN,
    RLO,
    RLOAD,
    RLV,
    RMAXLOAD,
    RROW,
    RS,
    RS0,
    RT,
    RV,
    RV_F,
    RV_I,
    RWID,
    S_CLEAR,
    S_EXIT,
    SEVERE,
    SHORT_LAG,
    SIGNAL,
    SIM_HZ,
    START_FRONT,
    TIME,
    TRAFFIC_CRASHES,
    TTC,
    TURN,
    UP,
    V0Q,
    W_ARRIVAL,
    W_CAP,
    W_COLLISION,
    W_HARD,
    W_IMPOSED,
    W_JERK,
    W_PROGRESS,
    W_THR,
    W_TIME,
    X0,
    Y0,
    YELLOW_AT,
    YELLOW_DONE,
    BatchState,
    N,
    U,
)
from envs.departure.traffic import (
    CATEGORY_INDEX,
    COMMIT_BEYOND_STOP_LINE_M,
    STOCK_TRAFFIC_ACC_MPS2,
    TrafficParams,
    apply_route,
    category_table,
    collect_obstacles,
    decide_yellow,
    drop_leaving,
    ego_collisions,
    lane_lag,
    lane_visibility,
    set_clear_times,
    step_lane,
    update_route_bounds,
)

#: the ego's command and bound coincide within this tolerance [m/s²] (``accel_at_bound``)
AT_BOUND_TOL_MPS2 = 1e-9
#: the numeric info entries, in column order: (key, type, columns); "pair": per major lane (E, W)
INFO_FIELDS: tuple[tuple[str, type, int], ...] = (
    ("accel_at_bound", bool, 1), ("applied_acceleration_mps2", float, 1), ("command_acceleration_mps2", float, 1),
    ("a_max_mps2", float, 1), ("a_min_mps2", float, 1), ("speed_mps", float, 1), ("grade_pct", float, 1),
    ("ego_load_kg", float, 1), ("surface_mu", float, 1), ("signal_green", bool, 1), ("lag_s", float, 2),
    ("lag_visible_s", float, 2), ("conflict_occupied", bool, 2), ("lag_inattentive", bool, 2),
    ("visible_vehicles", int, 2), ("ego_clear_time_s", float, 2), ("leader_gap_m", float, 1),
    ("ego_front_m", float, 1), ("traffic_crashes", int, 1), ("elapsed_s", float, 1), ("is_success", bool, 1),
    ("safe_success", bool, 1), ("crashed", bool, 1), ("red_light_violation", bool, 1), ("cleared", bool, 1),
    ("clear_or_elapsed_s", float, 1), ("max_decel_imposed_mps2", float, 1), ("hard_braking_events", int, 1),
    ("severe_braking_events", int, 1), ("pet_s", float, 1), ("committed", bool, 1), ("accepted_lag_s", float, 2),
    ("short_lag_accepted", bool, 1), ("jerk_rms", float, 1),
)
#: the info entries that are strings of the episode's settings (constant over an episode)
STRING_FIELDS = ("ego_category", "manoeuvre", "acceleration_limits", "traffic_acceleration_limits",
                 "acceleration_model")
#: every info key in the order of the env's info dict
INFO_ORDER = ("accel_at_bound", "applied_acceleration_mps2", "command_acceleration_mps2", "a_max_mps2", "a_min_mps2",
              "speed_mps", "grade_pct", "ego_category", "ego_load_kg", "manoeuvre", "acceleration_limits",
              "traffic_acceleration_limits", "acceleration_model", "surface_mu", "signal_green", "lag_s",
              "lag_visible_s", "conflict_occupied", "lag_inattentive", "visible_vehicles", "ego_clear_time_s",
              "leader_gap_m", "ego_front_m", "traffic_crashes", "elapsed_s", "is_success", "safe_success", "crashed",
              "red_light_violation", "cleared", "clear_or_elapsed_s", "max_decel_imposed_mps2", "hard_braking_events",
              "severe_braking_events", "pet_s", "committed", "accepted_lag_s", "short_lag_accepted", "jerk_rms")
#: the info entries of an episode's outcome (what Monitor wrappers and the evaluation read at its end)
EPISODE_FIELDS = ("is_success", "safe_success", "crashed", "red_light_violation", "cleared", "clear_or_elapsed_s",
                  "max_decel_imposed_mps2", "hard_braking_events", "severe_braking_events", "pet_s", "committed",
                  "short_lag_accepted", "jerk_rms", "traffic_crashes", "elapsed_s")


def _columns() -> dict[str, int]:
    out, c = {}, 0
    for key, _, width in INFO_FIELDS:
        out[key] = c
        c += width
    return out


INFO_COLUMN = _columns()
N_INFO = sum(width for _, _, width in INFO_FIELDS)
(I_AT_BOUND, I_A, I_CMD, I_AMAX, I_AMIN, I_SPEED, I_GRADE, I_LOAD, I_MU, I_GREEN, I_LAG, I_LAGVIS, I_OCCUPIED,
 I_LAGINATT, I_VISIBLE, I_CLEAR, I_LEADER, I_FRONT, I_TCRASH, I_ELAPSED, I_SUCCESS, I_SAFE, I_CRASHED, I_RLV,
 I_CLEARED, I_CLEAR_OR, I_MAXDEC, I_HARD, I_SEVERE, I_PET, I_COMMITTED, I_ACCLAG, I_SHORT,
 I_JERK) = (INFO_COLUMN[key] for key, _, _ in INFO_FIELDS)
#: the visibility argument of a lane query that counts every vehicle
NO_VISIBILITY = np.zeros((2, 1), dtype=np.bool_)
#: fields of a step's tally (what one policy step accumulates over its frames)
T_START_FRONT, T_MAX_BEFORE, T_ELAPSED, T_VARIATION, T_MAX_IMPOSED = range(5)


def first_records(flow_vph: float) -> int:
    """Records drawn per lane at reset before the pre-placement (more follow on demand): the vehicles a 390 m
    stretch holds at ``flow_vph`` [veh/h] and 13.9 m/s, and a few more — a guess, any value gives the same episode."""
    return 3 + int(flow_vph * 390.0 / (3600.0 * 13.9))


# ---------------------------------------------------------------- kernels: one frame
# The kernels of one episode take its rows of the batch arrays (:mod:`envs.departure.state`): ``pf``, ``pg``
# priority vehicles (lane, vehicle, field), ``ln``, ``lf`` lanes, ``rcf``, ``rcg`` arrival records (lane, record,
# field), ``rf``, ``rg`` route vehicles (slot, field), ``e``, ``ei`` the episode, ``gp`` the ego's grade profile,
# ``cats`` the categories; ``bank_f``, ``bank_i`` the bound tables (:mod:`envs.departure.bound_tables`).
@kernel
def minor_green(e: NDArray[np.float64], ei: NDArray[np.int64]) -> bool:
    """The minor approach may go now (always without a signal)."""
    return not ei[SIGNAL] or e[TIME] >= e[GREEN_S]


@kernel
def major_stop_line(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], e: NDArray[np.float64],
                    ei: NDArray[np.int64]) -> bool:
    """Signal variant: whether the major road must stop now; at yellow onset its drivers decide."""
    if not ei[SIGNAL]:
        return False
    stop_line = e[TIME] >= e[YELLOW_AT]
    if stop_line and not ei[YELLOW_DONE]:
        for k in range(2):
            decide_yellow(pf, pg, ln, k, YELLOW_STOP_DECEL_MPS2)
        ei[YELLOW_DONE] = 1
    return stop_line


@kernel
def ego_frame(rf: NDArray[np.float64], rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64],
              gp: NDArray[np.float64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64],
              tally: NDArray[np.float64]) -> None:
    """The ego's command of the step's level (the episode's action map, :mod:`envs.departure.actions`), bounded and
    integrated; accumulate its jerk and the frame's time."""
    dt = e[DT]
    a_prev = rf[EGO, RA]
    update_route_bounds(rf, rg, e, ei, gp, bank_f, bank_i, EGO, STOCK_EGO_ACC_MPS2)
    u, lo, hi, mode = e[U], rf[EGO, RLO], rf[EGO, RHI], ei[ACTION_MAP]
    if mode == MAP_NOMINAL:
        command = u * e[NOM_HI] if u >= 0.0 else -u * e[NOM_LO]
    elif mode == MAP_FEASIBLE:
        command = u * hi if u >= 0.0 else -u * lo
    elif mode == MAP_LINEAR:  # highway-env's utils.lmap of u from [-1, 1] onto the range
        command = e[NOM_LO] + (u + 1.0) * (e[NOM_HI] - e[NOM_LO]) / 2.0
    else:  # MAP_TRACK: highway-env's MDPVehicle speed control toward the target speed u [m/s]
        command = KP_A_PER_S * (u - rf[EGO, RV])
    a = apply_route(rf, EGO, command, dt)
    tol = AT_BOUND_TOL_MPS2
    ei[AT_BOUND] = int((command > hi + tol and a >= hi - tol) or (command < lo - tol and a <= lo + tol))
    jerk = (a - a_prev) / dt
    tally[T_VARIATION] += abs(a - a_prev)  # reward: ∫ |jerk| dt, frequency-independent
    tally[T_ELAPSED] += dt
    e[JERK_SQ] += jerk * jerk


@kernel
def update_events(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], rg: NDArray[np.int64],
                  e: NDArray[np.float64], ei: NDArray[np.int64]) -> None:
    """PET at every conflict area of the ego and the lags per lane, the accepted lag at the frame the ego commits
    (front past the stop line, as the traffic sees it), red-light violation, time to clear, arrival."""
    t, s, length = e[TIME], rf[EGO, RS], rf[EGO, RLEN]
    for k in range(2):
        kind = rg[EGO, KIND0 + k]
        if kind == 0:
            e[LAGS0 + k] = math.inf
            continue
        area = ENTRY0 + 4 * k
        lag, occupied, _ = lane_lag(pf, ln, k, rf[EGO, area], rf[EGO, area + 1], NO_VISIBILITY, False)
        out_m = rf[EGO, area + 3] if kind == CROSS else e[S_CLEAR] + 0.5 * length
        p = PET_FIELDS[k]
        pet = pet_update(e[p], e[p + 1], e[p + 2], ei[PET_SEEN0 + k] != 0, e[p + 3], t, s >= rf[EGO, area + 2],
                         s >= out_m, occupied)
        e[p], e[p + 1], e[p + 2], e[p + 3] = pet[0], pet[1], pet[2], pet[4]
        ei[PET_SEEN0 + k] = int(pet[3])
        e[LAGS0 + k] = lag
    if s + 0.5 * length >= COMMIT_BEYOND_STOP_LINE_M and not ei[COMMITTED]:
        ei[COMMITTED] = 1
        e[ACC_LAG0], e[ACC_LAG1] = e[LAGS0], e[LAGS0 + 1]
        ei[SHORT_LAG] = int(short_lag(e[LAGS0], e[LAGS0 + 1], rf[EGO, CLEAR0], rf[EGO, CLEAR0 + 1]))
    if not minor_green(e, ei) and s >= e[RED_ENTRY]:
        ei[RLV] = 1
    if math.isnan(e[TTC]) and s - 0.5 * length >= e[S_CLEAR]:
        e[TTC] = t
    if s + 0.5 * length >= e[S_EXIT]:
        ei[ARRIVED] = 1


@kernel
def frame(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], lf: NDArray[np.float64],
          rcf: NDArray[np.float64], rcg: NDArray[np.int64], rf: NDArray[np.float64], rg: NDArray[np.int64],
          e: NDArray[np.float64], ei: NDArray[np.int64], gp: NDArray[np.float64], cats: NDArray[np.float64],
          bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], tally: NDArray[np.float64],
          scratch: NDArray[np.float64], obstacles: NDArray[np.float64]) -> None:
    """One frame of an episode: priority lanes, queue, ego, clock, arrivals, collisions, episode events."""
    dt, t = e[DT], e[TIME]
    stop_line = major_stop_line(pf, pg, ln, e, ei)
    frame_imposed = 0.0  # safety metrics: the frame's largest imposed deceleration [m/s²]
    for k in range(2):
        n_obstacles = collect_obstacles(rf, rg, e, ei, k, t, obstacles)
        crashes, imposed = step_lane(pf, pg, ln, k, bank_f, bank_i, dt, t, obstacles, n_obstacles, stop_line,
                                     STOCK_TRAFFIC_ACC_MPS2, scratch)
        ei[TRAFFIC_CRASHES] += crashes
        frame_imposed = max(frame_imposed, imposed)
    tally[T_MAX_IMPOSED] = max(tally[T_MAX_IMPOSED], frame_imposed)
    hard, severe = braking_onsets(e[LAST_IMPOSED], frame_imposed)
    ei[HARD] += hard
    ei[SEVERE] += severe
    e[LAST_IMPOSED] = frame_imposed
    step_queue(pf, ln, rf, rg, e, ei, gp, bank_f, bank_i, minor_green(e, ei), e[V0Q], dt)
    ego_frame(rf, rg, e, ei, gp, bank_f, bank_i, tally)
    ei[FRAMES] += 1
    t = ei[FRAMES] / ei[SIM_HZ]  # exact multiples of the frame time
    e[TIME] = t
    for k in range(2):
        drop_leaving(pf, pg, ln, k)
        spawn_lane(pf, pg, ln, lf, rcf, rcg, k, cats, ei, bank_f, bank_i, t, e[MU])
    crashed, traffic_crashes = ego_collisions(pf, ln, rf, e, ei)
    if crashed:
        ei[CRASHED] = 1
    ei[TRAFFIC_CRASHES] += traffic_crashes
    update_events(pf, ln, rf, rg, e, ei)


@kernel
def ended(ei: NDArray[np.int64]) -> bool:
    """A crash, a red-light violation or the arrival: the episode terminates."""
    return ei[CRASHED] != 0 or ei[RLV] != 0 or ei[ARRIVED] != 0


# ---------------------------------------------------------------- kernels: outputs
@kernel
def visibility(pf: NDArray[np.float64], ln: NDArray[np.int64], rf: NDArray[np.float64], e: NDArray[np.float64],
               ei: NDArray[np.int64], visible: NDArray[np.bool_]) -> tuple[int, int]:
    """Per lane, which priority vehicles the ego's driver sees past the occlusion's buildings (into ``visible``),
    from its eye :data:`envs.departure.road.DRIVER_EYE_BEHIND_FRONT_M` behind the front bumper; returns how many
    per lane (all without occlusion)."""
    if not ei[OCC]:
        return ln[0, N], ln[1, N]
    eye = rf[EGO, RS] + 0.5 * rf[EGO, RLEN] - DRIVER_EYE_BEHIND_FRONT_M
    eye_x, eye_y, _ = route_pose(e[X0], e[Y0], e[RADIUS], ei[TURN], eye)
    seen0 = lane_visibility(pf, ln, 0, e[OCC_LAT], e[OCC_Y], eye_x, eye_y, visible)
    seen1 = lane_visibility(pf, ln, 1, e[OCC_LAT], e[OCC_Y], eye_x, eye_y, visible)
    return seen0, seen1


@kernel
def fill_conflicts(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], rf: NDArray[np.float64],
                   rg: NDArray[np.int64], ei: NDArray[np.int64], visible: NDArray[np.bool_],
                   row: NDArray[np.float64]) -> None:
    """Per major lane (E, W): ``lag_s`` [s] until the next priority vehicle reaches the ego's conflict area,
    ``lag_visible_s`` the same for the next one the driver sees, ``conflict_occupied``, and ``lag_inattentive``,
    whether the vehicle of ``lag_s`` is inattentive."""
    use_visible = ei[OCC] != 0
    for k in range(2):
        if rg[EGO, KIND0 + k] == 0:
            lag, occupied, nxt, seen = math.inf, False, -1, math.inf
        else:
            area = ENTRY0 + 4 * k
            entry, exit_ = rf[EGO, area], rf[EGO, area + 1]
            lag, occupied, nxt = lane_lag(pf, ln, k, entry, exit_, visible, False)
            seen = lane_lag(pf, ln, k, entry, exit_, visible, True)[0] if use_visible else lag
        row[I_LAG + k], row[I_LAGVIS + k], row[I_OCCUPIED + k] = lag, seen, flag(occupied)
        row[I_LAGINATT + k] = flag(nxt >= 0 and pg[k, nxt, INATT] != 0)


@kernel
def fill_metrics(e: NDArray[np.float64], ei: NDArray[np.int64], row: NDArray[np.float64]) -> None:
    """The info entries of the episode metrics now (:meth:`envs.departure.metrics.EpisodeMetrics.info`)."""
    t = e[TIME]
    crashed, failed, arrived = ei[CRASHED] != 0, ei[CRASHED] != 0 or ei[RLV] != 0, ei[ARRIVED] != 0
    cleared = not math.isnan(e[TTC])
    row[I_TCRASH], row[I_ELAPSED] = ei[TRAFFIC_CRASHES], t
    row[I_SUCCESS] = flag(arrived and not crashed)
    row[I_SAFE] = flag(arrived and not failed and e[MAX_IMPOSED] <= HARD_BRAKING_MPS2)
    row[I_CRASHED], row[I_RLV], row[I_CLEARED] = flag(crashed), flag(ei[RLV] != 0), flag(cleared)
    row[I_CLEAR_OR] = e[TTC] if cleared else t
    row[I_MAXDEC], row[I_HARD], row[I_SEVERE] = e[MAX_IMPOSED], ei[HARD], ei[SEVERE]
    p0, p1 = PET_FIELDS
    row[I_PET] = min(pet_value(e[p0 + 1], ei[PET_SEEN0] != 0, e[p0 + 3], t, e[LAGS0]),
                     pet_value(e[p1 + 1], ei[PET_SEEN0 + 1] != 0, e[p1 + 3], t, e[LAGS0 + 1]))
    row[I_COMMITTED] = ei[COMMITTED]
    committed = ei[COMMITTED] != 0
    row[I_ACCLAG] = e[ACC_LAG0] if committed else math.inf
    row[I_ACCLAG + 1] = e[ACC_LAG1] if committed else math.inf
    row[I_SHORT] = ei[SHORT_LAG]
    row[I_JERK] = math.sqrt(e[JERK_SQ] / ei[FRAMES]) if ei[FRAMES] else 0.0


@kernel
def observe(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], rf: NDArray[np.float64],
            rg: NDArray[np.int64], e: NDArray[np.float64], ei: NDArray[np.int64], codes: NDArray[np.int64],
            vehicles_per_lane: int, kin_i: NDArray[np.int64], kin_f: NDArray[np.float64], obs: NDArray[np.float32],
            row: NDArray[np.float64]) -> None:
    """The observation (the env's own, or highway-env's Kinematics if ``kin_i`` says so) and the info row of an
    episode now."""
    visible = np.ones((2, max(ln[0, N], ln[1, N], 1)), dtype=np.bool_)
    seen0, seen1 = visibility(pf, ln, rf, e, ei, visible)
    if kin_i[K_ON]:
        fill_kinematics(pf, ln, rf, e, ei, visible, ei[OCC] != 0, kin_i, kin_f, obs)
    else:
        fill_observation(pf, ln, rf, rg, e, ei, codes, vehicles_per_lane, visible, ei[OCC] != 0, obs)
    row[I_AT_BOUND], row[I_A], row[I_CMD] = ei[AT_BOUND], rf[EGO, RA], rf[EGO, RCMD]
    row[I_AMAX], row[I_AMIN], row[I_SPEED], row[I_GRADE] = rf[EGO, RHI], rf[EGO, RLO], rf[EGO, RV], rf[EGO, RGRADE]
    row[I_LOAD], row[I_MU], row[I_GREEN] = rf[EGO, RLOAD], e[MU], flag(minor_green(e, ei))
    fill_conflicts(pf, pg, ln, rf, rg, ei, visible, row)
    row[I_VISIBLE], row[I_VISIBLE + 1] = seen0, seen1
    row[I_CLEAR], row[I_CLEAR + 1] = rf[EGO, CLEAR0], rf[EGO, CLEAR0 + 1]
    qn = ei[QN]
    front = rf[EGO, RS] + 0.5 * rf[EGO, RLEN]
    row[I_LEADER] = rf[qn - 1, RS] - 0.5 * rf[qn - 1, RLEN] - front if qn else math.inf
    row[I_FRONT] = front
    fill_metrics(e, ei, row)


# ---------------------------------------------------------------- kernels: step and reset
@kernel
def step_episode(st: tuple[Any, ...], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], b: int, u: float,
                 codes: NDArray[np.int64], vehicles_per_lane: int, kin_i: NDArray[np.int64],
                 kin_f: NDArray[np.float64], obs: NDArray[np.float32],
                 row: NDArray[np.float64]) -> tuple[float, bool, bool]:
    """One policy step of episode ``b`` with action level ``u``: the frames of one policy period (stopping early
    once the episode has ended), then (reward, terminated, truncated), and its observation and info row."""
    pf, pg, ln, lf = st[PV_F][b], st[PV_I][b], st[LN_I][b], st[LN_F][b]
    rcf, rcg, rf, rg = st[RC_F][b], st[RC_I][b], st[RV_F][b], st[RV_I][b]
    e, ei, gp, cats = st[ENV_F][b], st[ENV_I][b], st[GP][b], st[CATS]
    e[U] = u
    tally = np.zeros(5)
    tally[T_START_FRONT] = rf[EGO, RS] + 0.5 * rf[EGO, RLEN]
    tally[T_MAX_BEFORE] = e[MAX_IMPOSED]
    scratch = np.empty(pf.shape[1])
    obstacles = np.empty((QUEUE_SLOTS + 1, 4))
    for _ in range(ei[FPS]):
        frame(pf, pg, ln, lf, rcf, rcg, rf, rg, e, ei, gp, cats, bank_f, bank_i, tally, scratch, obstacles)
        if ended(ei):
            break
    e[MAX_IMPOSED] = max(e[MAX_IMPOSED], tally[T_MAX_IMPOSED])
    e[ACCEL_VAR] += tally[T_VARIATION]
    front, exit_m = rf[EGO, RS] + 0.5 * rf[EGO, RLEN], e[S_EXIT]
    failed = ei[CRASHED] != 0 or ei[RLV] != 0
    reward = reward_of(e[W_PROGRESS], e[W_ARRIVAL], e[W_COLLISION], e[W_TIME], e[W_JERK], e[W_CAP], e[W_IMPOSED],
                       e[W_HARD], e[W_THR], tally[T_ELAPSED], tally[T_VARIATION], tally[T_MAX_BEFORE],
                       e[MAX_IMPOSED], e[ACCEL_VAR], min(front, exit_m) - tally[T_START_FRONT],
                       exit_m - e[START_FRONT], failed, ei[ARRIVED] != 0)
    terminated = ended(ei)
    truncated = not terminated and e[TIME] >= e[DURATION] - 1e-9
    observe(pf, pg, ln, rf, rg, e, ei, codes, vehicles_per_lane, kin_i, kin_f, obs, row)
    return reward, terminated, truncated


@kernel
def step_batch(st: tuple[Any, ...], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64],
               index: NDArray[np.int64], u: NDArray[np.float64], codes: NDArray[np.int64], vehicles_per_lane: int,
               kin_i: NDArray[np.int64], kin_f: NDArray[np.float64], obs: NDArray[np.float32],
               info: NDArray[np.float64], reward: NDArray[np.float64], terminated: NDArray[np.bool_],
               truncated: NDArray[np.bool_]) -> None:
    """:func:`step_episode` of every episode ``index[j]`` with level ``u[j]``, into row ``index[j]`` of the outputs."""
    for j in range(index.size):
        b = index[j]
        reward[b], terminated[b], truncated[b] = step_episode(st, bank_f, bank_i, b, u[j], codes, vehicles_per_lane,
                                                              kin_i, kin_f, obs[b], info[b])


@kernel
def populate(st: tuple[Any, ...], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], b: int, k: int,
             has_flow: bool) -> int:
    """:func:`envs.departure.arrivals.populate_lane` of lane ``k`` of episode ``b``."""
    return populate_lane(st[PV_F][b], st[PV_I][b], st[LN_I][b], st[LN_F][b], st[RC_F][b], st[RC_I][b], k, st[CATS],
                         st[ENV_I][b], bank_f, bank_i, has_flow, st[ENV_F][b, MU])


@kernel
def finish_reset(st: tuple[Any, ...], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], b: int,
                 codes: NDArray[np.int64], vehicles_per_lane: int, kin_i: NDArray[np.int64],
                 kin_f: NDArray[np.float64], obs: NDArray[np.float32], row: NDArray[np.float64]) -> None:
    """Place the queue and the ego of episode ``b`` (lanes already populated), with their bounds and clearing
    times, and write the first observation and info row."""
    pf, pg, ln = st[PV_F][b], st[PV_I][b], st[LN_I][b]
    rf, rg, e, ei, gp = st[RV_F][b], st[RV_I][b], st[ENV_F][b], st[ENV_I][b], st[GP][b]
    front = place_queue(rf, rg, e, ei, gp, bank_f, bank_i, e[V0Q])
    length = rf[EGO, RLEN]
    rf[EGO, RS] = front - 0.5 * length
    update_route_bounds(rf, rg, e, ei, gp, bank_f, bank_i, EGO, STOCK_EGO_ACC_MPS2)
    set_clear_times(rf, rg, e, ei, gp, bank_f, bank_i, EGO, -0.5 * length, False, 0.0, e[S_CLEAR], STOCK_EGO_ACC_MPS2)
    e[START_FRONT] = rf[EGO, RS] + 0.5 * length
    red_entry = math.inf  # route coordinate at which the ego enters the major road
    for k in range(2):
        if rg[EGO, KIND0 + k] != 0:
            red_entry = min(red_entry, rf[EGO, ENTRY0 + 4 * k + 2])
    e[RED_ENTRY] = red_entry
    observe(pf, pg, ln, rf, rg, e, ei, codes, vehicles_per_lane, kin_i, kin_f, obs, row)


# ---------------------------------------------------------------- Python side
@dataclass
class Episode:
    """The Python side of one episode of the batch: its settings, generators and the objects of its scene."""

    settings: DepartureSettings
    registry: LimitsRegistry
    seed: int
    route: Route
    ego: VehicleCategory
    grade_pct: float
    flow_vph: float
    signal: SignalTiming | None
    arrivals: PriorityArrivals
    strings: tuple[str, ...]  #: the string info values (:data:`STRING_FIELDS`)


class DepartureCore:
    """``n`` departure episodes in one struct-of-arrays state (module docstring).

    ``features``, ``vehicles_per_lane``, ``kinematics``: the observation shared by the batch (the env's own layout,
    :mod:`envs.departure.observation`, or with ``kinematics`` highway-env's, :mod:`envs.departure.kinematics`)."""

    def __init__(self, n: int, features: Sequence[str], vehicles_per_lane: int,
                 kinematics: KinematicsSpec | None = None) -> None:
        self.n = n
        self.state = BatchState(n, category_table())
        self.bank = BoundBank()
        self.set_observation(features, vehicles_per_lane, kinematics)
        self.info_rows = np.zeros((n, N_INFO))
        self.reward = np.zeros(n)
        self.terminated = np.zeros(n, dtype=bool)
        self.truncated = np.zeros(n, dtype=bool)
        self.episodes: list[Episode | None] = [None] * n
        #: per episode: the stream of training episode seeds (``reset`` without a seed)
        self.seed_streams: list[np.random.Generator | None] = [None] * n
        self._all = np.arange(n, dtype=np.int64)

    def set_observation(self, features: Sequence[str], vehicles_per_lane: int,
                        kinematics: KinematicsSpec | None) -> None:
        """The observation of the batch (class docstring), from the next reset or step on; :attr:`obs` holds each
        episode's observation flat, :attr:`obs_shape` its shape."""
        self.codes = feature_codes(features)
        self.vehicles_per_lane = int(vehicles_per_lane)
        self.kinematics = kinematics
        self.kin_i, self.kin_f = (OFF_I, OFF_F) if kinematics is None else kinematics.arrays()
        self.obs_shape: tuple[int, ...] = ((observation_size(features, vehicles_per_lane),) if kinematics is None
                                           else kinematics.shape)
        self.obs_size = int(np.prod(self.obs_shape))
        self.obs = np.zeros((self.n, self.obs_size), dtype=np.float32)

    def observation_space(self) -> spaces.Box:
        """One episode's observation space: ``Box(-5, 5, (n,), float32)`` (the env's own) or highway-env's
        Kinematics space."""
        if self.kinematics is not None:
            return self.kinematics.space()
        return spaces.Box(-OBS_BOUND, OBS_BOUND, self.obs_shape, np.float32)

    def observation(self, b: int) -> NDArray[np.float32]:
        """A copy of episode ``b``'s observation, in :attr:`obs_shape`."""
        return self.obs[b].reshape(self.obs_shape).copy()

    def observations(self) -> NDArray[np.float32]:
        """A copy of every episode's observation, (n, *:attr:`obs_shape`)."""
        return self.obs.reshape((self.n, *self.obs_shape)).copy()

    def step_levels(self, action: ActionSpec, actions: NDArray[Any], index: NDArray[np.int64] | None = None
                    ) -> NDArray[np.float64]:
        """The levels of the coming step of the episodes ``index`` (default: all) for their ``actions`` (checked
        against ``action``'s space), from their egos' speeds and last levels
        (:meth:`envs.departure.actions.ActionSpec.step_levels`)."""
        idx = self._all if index is None else np.asarray(index, dtype=np.int64)
        return action.step_levels(actions, self.state.rv_f[idx, EGO, RV], self.state.env_f[idx, U])

    # ---------------------------------------------------------------- seeds
    def episode_seed(self, b: int, seed: int | None) -> int:
        """The seed of episode ``b``'s next episode: ``seed``, which also seeds its stream of training episode seeds
        (:func:`envs.departure.splits.seed_stream`), or without one the stream's next seed."""
        if seed is None:
            stream = self.seed_streams[b]
            if stream is None:
                stream = self.seed_streams[b] = seed_stream(None)
            return draw_training_seed(stream)
        self.seed_streams[b] = seed_stream(seed)
        return int(seed)

    # ---------------------------------------------------------------- bounds
    def descriptor(self, registry: LimitsRegistry, category: VehicleCategory, load_kg: float, realistic: bool,
                   surface_mu: float) -> Descriptor:
        """The bound descriptor of a vehicle (:mod:`envs.departure.bound_tables`)."""
        return self.bank.descriptor(vehicle_limits(registry, category, realistic), load_kg, surface_mu)

    @staticmethod
    def bound(registry: LimitsRegistry, category: VehicleCategory, load_kg: float, realistic: bool,
              surface_mu: float) -> VehicleBound | None:
        """The :class:`envs.bounds.VehicleBound` of a vehicle (None under stock limits), for inspection."""
        return VehicleBound.make(registry, category, load_kg, surface_mu) if realistic else None

    # ---------------------------------------------------------------- reset
    def reset(self, b: int, settings: DepartureSettings, registry: LimitsRegistry, rng: np.random.Generator,
              seed: int) -> None:
        """Start episode ``b`` with the settings ``settings`` from the generator ``rng`` seeded with ``seed``:
        every draw of the scenario, then the compiled placement; writes row ``b`` of :attr:`obs` and the info."""
        st, state = settings, self.state
        route_name = st.manoeuvres[int(rng.integers(len(st.manoeuvres)))]
        cat, load = sample_choice(st.ego, rng)
        grade = _uniform(rng, st.grade_pct)
        flow = _uniform(rng, st.flow_vph)
        wait = float(rng.uniform(*st.signal_wait_s))
        signal = SignalTiming(wait) if st.control == "signal" else None
        queue = draw_queue(st.queue_length, st.mix, rng)
        traffic_realistic = st.traffic_mode == "realistic"

        def describe(c: VehicleCategory, load_kg: float) -> Descriptor:
            return self.descriptor(registry, c, load_kg, traffic_realistic, st.surface_mu)

        def bound_file(c: VehicleCategory) -> tuple[int, int]:
            return self.bank.file(vehicle_limits(registry, c, traffic_realistic), st.surface_mu)

        arrivals = PriorityArrivals(rng, st.mix, st.traffic_speed_mps, flow, TrafficParams(), st.inattentive_share,
                                    state, b, bound_file=bound_file)
        route = make_route(route_name)
        self._write_episode(b, st, route, route_name, grade, signal, len(queue))
        self._write_profile(b, *route.grade_points(grade))
        straight = make_route("straight")
        for j, (qcat, qload) in enumerate(queue):
            self._write_vehicle(b, j, straight, qcat, qload, describe(qcat, qload))
        self._write_vehicle(b, EGO, route, cat, load,
                            self.descriptor(registry, cat, load, st.mode == "realistic", st.surface_mu))
        arrivals.start()
        for k in range(2):
            arrivals.draw_records(k, first_records(flow))
        self._populate(b, arrivals, flow > 0.0)
        finish_reset(state.arrays, *self.bank.arrays(), b, self.codes, self.vehicles_per_lane, self.kin_i, self.kin_f,
                     self.obs[b], self.info_rows[b])
        self.episodes[b] = Episode(st, registry, seed, route, cat, grade, flow, signal, arrivals,
                                   (cat.name, route_name, st.mode, st.traffic_mode, st.model))

    def _populate(self, b: int, arrivals: PriorityArrivals, has_flow: bool) -> None:
        """Pre-place both lanes, drawing more records until each lane has enough."""
        for k in range(2):
            while (outcome := populate(self.state.arrays, *self.bank.arrays(), b, k, has_flow)) != PLACED:
                if outcome == NEED_ROOM:
                    self.state.ensure_capacity(vehicles=2 * self.state.vehicle_capacity)
                else:
                    arrivals.draw_records(k, max(RECORD_CHUNK, int(self.state.ln_i[b, k, NREC]) // 2))

    def _write_episode(self, b: int, st: DepartureSettings, route: Route, route_name: str, grade: float,
                       signal: SignalTiming | None, queue_length: int) -> None:
        """Row ``b`` of the episode arrays: settings, route, clock and metrics at their start."""
        e, ei = self.state.env_f[b], self.state.env_i[b]
        e[:] = 0.0
        ei[:] = 0
        e[DT], e[DURATION] = 1.0 / st.sim_hz, st.duration_s
        e[NOM_LO], e[NOM_HI] = st.action.range_mps2
        e[U] = st.action.initial_level()
        e[V0Q], e[MU], e[GRADE_EP] = st.traffic_speed_mps, st.surface_mu, grade
        if signal is not None:
            e[GREEN_S], e[YELLOW_AT] = signal.green_s, signal.major_yellow_s
        if st.occlusion is not None:
            e[OCC_LAT], e[OCC_Y] = st.occlusion.corner_lateral_m, st.occlusion.corner_y_m
        w = st.reward
        (e[W_PROGRESS], e[W_ARRIVAL], e[W_COLLISION], e[W_TIME], e[W_JERK], e[W_CAP], e[W_IMPOSED], e[W_HARD],
         e[W_THR]) = (w.progress, w.arrival, w.collision, w.time, w.jerk, w.jerk_variation_cap_mps2, w.imposed_decel,
                      w.hard_braking, w.imposed_decel_threshold_mps2)
        e[TTC] = math.nan
        e[LAGS0], e[LAGS0 + 1] = math.inf, math.inf
        for p in PET_FIELDS:  # ego in, ego out, last occupied, PET
            e[p], e[p + 1], e[p + 2], e[p + 3] = math.inf, math.inf, -math.inf, math.inf
        e[X0], e[Y0], e[RADIUS], e[S_CLEAR], e[S_EXIT] = route.x0_m, route.y0_m, route.radius_m, route.s_clear_m, \
            route.s_exit_m
        ei[SIGNAL], ei[OCC] = signal is not None, st.occlusion is not None
        ei[ACTION_MAP] = st.action.map_code
        ei[FPS], ei[SIM_HZ] = st.sim_hz // st.policy_hz, st.sim_hz
        ei[MANOEUVRE], ei[TURN], ei[QN] = MANOEUVRES.index(route_name), route.turn, queue_length

    def _write_profile(self, b: int, xs: tuple[float, ...], ys: tuple[float, ...]) -> None:
        """The points of the ego route's grade profile (:meth:`envs.departure.road.Route.grade_points`) into row
        ``b``."""
        if len(xs) > GP_MAX:
            raise ValueError(f"a grade profile of {len(xs)} points (at most {GP_MAX})")
        self.state.gp[b, 0, :len(xs)] = xs
        self.state.gp[b, 1, :len(ys)] = ys
        self.state.env_i[b, GP_N] = len(xs)

    def _write_vehicle(self, b: int, slot: int, route: Route, cat: VehicleCategory, load_kg: float,
                       descriptor: Descriptor) -> None:
        """Route vehicle ``slot`` of row ``b``: its category, load, bound and conflict areas, at rest."""
        row = self.state.category_row(cat)
        r, g = self.state.rv_f[b, slot], self.state.rv_i[b, slot]
        r[:] = 0.0
        g[:] = 0
        c = self.state.cats[row]
        r[RLOAD], r[RLEN], r[RWID], r[RBRAKE], r[RMAXLOAD] = load_kg, cat.length_m, cat.width_m, \
            cat.brake_decel_mps2, cat.max_load_kg
        r[RACC], r[RDEC], r[RT], r[RS0] = c[C_ACC], c[C_DEC], c[C_T], c[C_S0]
        kind, file, k0, k1, w = descriptor
        g[RCAT], g[RBKIND], g[RBFILE], g[RBK0], g[RBK1], r[RBW] = CATEGORY_INDEX[cat.base_name], kind, file, k0, k1, w
        g[RROW] = row
        for f in COMMIT_FIELDS:
            r[f] = math.inf
        for k, area in enumerate(conflict_areas(route, cat.length_m, cat.width_m)):
            if area is not None:
                g[KIND0 + k] = area.kind
                r[ENTRY0 + 4 * k:ENTRY0 + 4 * k + 4] = area.entry_s_m, area.exit_s_m, area.route_in_m, area.route_out_m

    # ---------------------------------------------------------------- step
    def prepare(self) -> None:
        """Before a step: draw the records the lanes may need and grow the arrays the vehicles may need."""
        ln = self.state.ln_i
        low = np.nonzero(ln[:, :, HASUP].astype(bool) & (ln[:, :, NREC] - ln[:, :, UP] <= RECORD_MARGIN))
        for b, k in zip(*low, strict=True):
            episode = self.episodes[int(b)]
            if episode is not None:
                episode.arrivals.draw_records(int(k), RECORD_CHUNK)
        fps = self.state.env_i[:, FPS]
        need = int((ln[:, :, N].max(axis=1) + fps).max()) + 2
        if need > self.state.vehicle_capacity:
            self.state.ensure_capacity(vehicles=need)

    def step(self, u: NDArray[np.float64], index: NDArray[np.int64] | None = None) -> None:
        """One policy step of the episodes ``index`` (default: all) with action levels ``u`` (one per index, in
        [-1, 1]): writes their rows of :attr:`obs`, :attr:`reward`, :attr:`terminated`, :attr:`truncated` and of
        the info."""
        self.prepare()
        idx = self._all if index is None else np.asarray(index, dtype=np.int64)
        step_batch(self.state.arrays, *self.bank.arrays(), idx, np.ascontiguousarray(u, dtype=np.float64), self.codes,
                   self.vehicles_per_lane, self.kin_i, self.kin_f, self.obs, self.info_rows, self.reward,
                   self.terminated, self.truncated)
        if self.state.env_i[idx, EXHAUSTED].any():
            raise RuntimeError("the arrival records ran out (the records margin is too small)")

    # ---------------------------------------------------------------- info
    def info(self, b: int) -> dict[str, Any]:
        """The info dict of episode ``b`` now (the env's ``info``)."""
        row = self.info_rows[b].tolist()
        episode = self.episodes[b]
        assert episode is not None
        values: dict[str, Any] = dict(zip(STRING_FIELDS, episode.strings, strict=True))
        for key, kind, width in INFO_FIELDS:
            c = INFO_COLUMN[key]
            values[key] = kind(row[c]) if width == 1 else (kind(row[c]), kind(row[c + 1]))
        return {key: values[key] for key in INFO_ORDER}

    def info_arrays(self, index: NDArray[np.int64] | None = None, keys: Sequence[str] | None = None) -> dict[str, Any]:
        """The info of the episodes ``index`` (default: all) as arrays, one row per episode: booleans, integers and
        floats as such, per-lane pairs as (n, 2) arrays, strings as object arrays; ``keys``: only these."""
        rows = self.info_rows if index is None else self.info_rows[index]
        episodes = self.episodes if index is None else [self.episodes[int(b)] for b in index]
        out: dict[str, Any] = {}
        wanted = set(INFO_ORDER if keys is None else keys)
        for key, kind, width in INFO_FIELDS:
            if key in wanted:
                c = INFO_COLUMN[key]
                block = rows[:, c] if width == 1 else rows[:, c:c + width]
                out[key] = block.astype({bool: np.bool_, int: np.int64, float: np.float64}[kind])
        for j, key in enumerate(STRING_FIELDS):
            if key in wanted:
                out[key] = np.array([None if e is None else e.strings[j] for e in episodes], dtype=object)
        return {key: out[key] for key in INFO_ORDER if key in out}

    # ---------------------------------------------------------------- bounds of the scene (views)
    def traffic_bound(self, b: int, category: VehicleCategory, load_kg: float) -> VehicleBound | None:
        """The bound of a priority or queue vehicle of episode ``b`` under its traffic limits (None: stock)."""
        episode = self.episodes[b]
        assert episode is not None
        st = episode.settings
        return self.bound(episode.registry, category, load_kg, st.traffic_mode == "realistic", st.surface_mu)

    def ego_bound(self, b: int, category: VehicleCategory, load_kg: float) -> VehicleBound | None:
        """The bound of episode ``b``'s ego under its limits (None: stock)."""
        episode = self.episodes[b]
        assert episode is not None
        st = episode.settings
        return self.bound(episode.registry, category, load_kg, st.mode == "realistic", st.surface_mu)


def _uniform(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    """Uniform on [low, high]; ``low`` without a random number when the range is a point."""
    lo, hi = bounds
    return float(rng.uniform(lo, hi)) if lo < hi else lo

