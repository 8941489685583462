"""The state of a batch of departure episodes: a struct of arrays with a leading batch dimension.

Every array's first axis is the episode (sub-environment) ``b``; the last axis of each is a set of
fields named by the integer constants below (``pv_f[b, lane, i, S]`` is the centre of vehicle i). The
batch kernels take the arrays as one tuple, :attr:`BatchState.arrays`, indexed by :data:`PV_F` ...
:data:`CATS`, and hand each episode's kernels that episode's rows (``pv_f[b]``, ``env_f[b]``, ...) as
plain arrays.

* **priority vehicles** (``pv_f``, ``pv_i``: episode, major lane, vehicle, field): per lane in driving
  order, index 0 the most downstream, ``ln_i[b, lane, N]`` of them;
* **lanes** (``ln_i``, ``ln_f``): the vehicle count and the lane's arrival stream: its drawn records, the
  first waiting one, the upcoming one and its arrival time (:mod:`envs.departure.arrivals`);
* **arrival records** (``rc_f``, ``rc_i``: episode, lane, record, field): the lane's drawn arrivals in
  arrival order, each with its headway behind the one before;
* **route vehicles** (``rv_f``, ``rv_i``: episode, slot, field): the minor-road queue in slots
  0 .. :data:`QUEUE_SLOTS` - 1 (front first, ``env_i[b, QN]`` of them) and the ego in slot :data:`EGO`;
* **episode** (``env_f``, ``env_i``): settings of the running episode, clock, signal, metrics;
* **grade profile** of the ego's route (``gp``: episode, (s, grade), point);
* **categories** (``cats``: row, field): their sizes, IDM parameters, brake capability and largest load, passed
  as data so that no kernel compiles them in. Rows 0, 1, 2 are V1, V2, V3
  (:data:`envs.departure.traffic.CATEGORY_INDEX`); a user category (config ``categories``) gets the next row
  when the batch first meets it (:meth:`BatchState.category_row`; :attr:`BatchState.categories` holds the
  category of each row).

Capacities (vehicles per lane, records per lane) grow on demand (:meth:`BatchState.ensure_capacity`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.categories import CATEGORIES, VehicleCategory

# ---------------------------------------------------------------- the arrays of the tuple
PV_F, PV_I, LN_I, LN_F, RC_F, RC_I, RV_F, RV_I, ENV_F, ENV_I, GP, CATS = range(12)

# ---------------------------------------------------------------- priority vehicles
#: float fields: centre [m], speed [m/s], applied acceleration [m/s²], length, width [m], IDM a, b [m/s²],
#: T [s], s0 [m], desired speed [m/s], reaction time [s], load [kg], braking bound [m/s²], bound weight w
S, V, A, LEN, WID, ACC, DEC, T, S0, V0, REACT, LOAD, LO, BW = range(14)
PV_NF = 14
#: int fields: category index, decided to run the yellow, inattentive, bound kind, file, k0, k1, record index
CAT, GO, INATT, BKIND, BFILE, BK0, BK1, REC = range(8)
PV_NI = 8

# ---------------------------------------------------------------- lanes
#: int fields: vehicles, first waiting record, upcoming record, records drawn, has an upcoming arrival,
#: vehicles that left the lane's end
N, WHEAD, UP, NREC, HASUP, LEFT = range(6)
LN_NI = 6
#: float fields: arrival time of the upcoming record [s], the uniform in [0, 0.3] of the first placement
NEXT_T, PRE_U = range(2)
LN_NF = 2

# ---------------------------------------------------------------- arrival records
#: float fields: load [kg], desired speed [m/s], reaction time [s], headway behind the record before [s]
R_LOAD, R_V0, R_REACT, R_H = range(4)
RC_NF = 4
#: int fields: category row, inattentive, entered the lane, bound kind and file of its category under the
#: episode's traffic limits (:mod:`envs.departure.bound_tables`)
R_CAT, R_INATT, R_ENTERED, R_KIND, R_FILE = range(5)
RC_NI = 5

# ---------------------------------------------------------------- route vehicles (queue and ego)
QUEUE_SLOTS = 4
EGO = QUEUE_SLOTS
RV_SLOTS = QUEUE_SLOTS + 1
#: float fields: centre route coordinate [m], speed [m/s], applied acceleration, command, lower and upper
#: bound [m/s²], grade at the centre [%], load [kg], length, width [m], bound weight, brake capability [m/s²],
#: time it committed to each lane [s] (inf: not yet), its clearing time of each lane [s], per lane the conflict
#: area (entry, exit lane coordinates; route coordinates of the centre in and out) [m], the category's largest
#: load [kg], IDM a, b [m/s²], T [s], s0 [m]
(RS, RV, RA, RCMD, RLO, RHI, RGRADE, RLOAD, RLEN, RWID, RBW, RBRAKE, COMMIT0, COMMIT1, CLEAR0, CLEAR1,
 ENTRY0, EXIT0, RIN0, ROUT0, ENTRY1, EXIT1, RIN1, ROUT1, RMAXLOAD, RACC, RDEC, RT, RS0) = range(29)
RV_NF = 29
#: per major lane: the offset of its area fields (entry, exit, route in, route out) and commitment / clearing
AREA_FIELDS = (ENTRY0, ENTRY1)
COMMIT_FIELDS = (COMMIT0, COMMIT1)
CLEAR_FIELDS = (CLEAR0, CLEAR1)
#: int fields: observed category (the index of :data:`envs.departure.traffic.CATEGORY_INDEX` of its base
#: category: a user category is observed as the shipped one it is built on), departed (queue), bound kind, file,
#: k0, k1, conflict kind with each lane, category row
RCAT, DEPARTED, RBKIND, RBFILE, RBK0, RBK1, KIND0, KIND1, RROW = range(9)
RV_NI = 9

# ---------------------------------------------------------------- episode
#: float fields: time [s], frame [s], duration [s], green at [s], major yellow at [s], nominal map of u = -1 and
#: +1 [m/s²], the queue's desired speed [m/s], surface μ, occlusion corner offset and y [m], reward weights
#: (progress, arrival, collision, time, jerk, jerk cap, imposed decel., hard braking, threshold), the ego's
#: start front [m], its route coordinate of entering the major road [m], action level u (a target speed [m/s] of
#: the tracking map), time to clear [s]
#: (NaN: not yet), largest imposed deceleration [m/s²], Σ jerk² , Σ |Δa| [m/s²], last frame's imposed decel.,
#: accepted lags [s], last frame's lags [s], PET trackers per lane (ego in, ego out, last occupied, PET) [s],
#: the ego route (x0, y0, radius, end of the junction area, exit) [m], the episode grade [%]
(TIME, DT, DURATION, GREEN_S, YELLOW_AT, NOM_LO, NOM_HI, V0Q, MU, OCC_LAT, OCC_Y,
 W_PROGRESS, W_ARRIVAL, W_COLLISION, W_TIME, W_JERK, W_CAP, W_IMPOSED, W_HARD, W_THR,
 START_FRONT, RED_ENTRY, U, TTC, MAX_IMPOSED, JERK_SQ, ACCEL_VAR, LAST_IMPOSED, ACC_LAG0, ACC_LAG1, LAGS0, LAGS1,
 PET_IN0, PET_OUT0, PET_LAST0, PET0, PET_IN1, PET_OUT1, PET_LAST1, PET1,
 X0, Y0, RADIUS, S_CLEAR, S_EXIT, GRADE_EP) = range(46)
ENV_NF = 46
#: per major lane: the offset of its PET tracker (ego in, ego out, last occupied, PET)
PET_FIELDS = (PET_IN0, PET_IN1)
#: int fields: signal variant, the action's map (:data:`envs.departure.actions.MAP_NOMINAL` ...), occlusion,
#: frames per step, simulation frequency [Hz],
#: frames so far, manoeuvre index, turn, queue vehicles, yellow decided, crashed, red-light violation, arrived,
#: traffic crashes, hard and severe braking events, committed, short lag accepted, at bound, PET seen after
#: per lane, grade-profile points, the arrival records ran out (a bug if set)
(SIGNAL, ACTION_MAP, OCC, FPS, SIM_HZ, FRAMES, MANOEUVRE, TURN, QN, YELLOW_DONE, CRASHED, RLV, ARRIVED,
 TRAFFIC_CRASHES, HARD, SEVERE, COMMITTED, SHORT_LAG, AT_BOUND, PET_SEEN0, PET_SEEN1, GP_N, EXHAUSTED) = range(23)
ENV_NI = 23
#: the most points of the ego's grade profile (a turn's: its first, ten on the arc, its last)
GP_MAX = 12

# ---------------------------------------------------------------- categories
#: float fields: length, width [m], IDM a, b [m/s²], T [s], s0 [m], brake capability [m/s²], largest load [kg]
C_LEN, C_WID, C_ACC, C_DEC, C_T, C_S0, C_BRAKE, C_MAXLOAD = range(8)
CAT_NF = 8
#: the categories of the first rows of ``cats``, in row order
SHIPPED_ROWS = ("V1", "V2", "V3")


def category_fields(cat: VehicleCategory) -> list[float]:
    """The row of ``cat`` in ``cats``: the fields ``C_*``."""
    idm = cat.idm
    return [cat.length_m, cat.width_m, idm.comfort_acc_mps2, idm.comfort_decel_mps2, idm.time_headway_s,
            idm.jam_gap_m, cat.brake_decel_mps2, cat.max_load_kg]


#: initial capacities: vehicles per lane (a 300 m lane holds at most ~55 vehicles, bumper to bumper 2 m
#: apart), records per lane
INITIAL_VEHICLES = 64
INITIAL_RECORDS = 32


class BatchState:
    """The arrays of ``n`` episodes (module docstring); :attr:`arrays` is the tuple the kernels take."""

    def __init__(self, n: int, cats: NDArray[np.float64], vehicles: int = INITIAL_VEHICLES,
                 records: int = INITIAL_RECORDS, categories: Sequence[VehicleCategory] | None = None) -> None:
        self.n = n
        self.cats = np.ascontiguousarray(cats, dtype=np.float64)
        #: the category of each row of ``cats`` (default: the shipped ones, :data:`SHIPPED_ROWS`)
        self.categories: list[VehicleCategory] = (
            [CATEGORIES[name] for name in SHIPPED_ROWS] if categories is None else list(categories))
        if len(self.categories) != self.cats.shape[0]:
            raise ValueError(f"{len(self.categories)} categories for {self.cats.shape[0]} rows of cats")
        self.pv_f = np.zeros((n, 2, vehicles, PV_NF))
        self.pv_i = np.zeros((n, 2, vehicles, PV_NI), dtype=np.int64)
        self.ln_i = np.zeros((n, 2, LN_NI), dtype=np.int64)
        self.ln_f = np.zeros((n, 2, LN_NF))
        self.rc_f = np.zeros((n, 2, records, RC_NF))
        self.rc_i = np.zeros((n, 2, records, RC_NI), dtype=np.int64)
        self.rv_f = np.zeros((n, RV_SLOTS, RV_NF))
        self.rv_i = np.zeros((n, RV_SLOTS, RV_NI), dtype=np.int64)
        self.env_f = np.zeros((n, ENV_NF))
        self.env_i = np.zeros((n, ENV_NI), dtype=np.int64)
        self.gp = np.zeros((n, 2, GP_MAX))
        self.arrays: tuple[NDArray[Any], ...] = ()
        self._pack()

    def _pack(self) -> None:
        self.arrays = (self.pv_f, self.pv_i, self.ln_i, self.ln_f, self.rc_f, self.rc_i, self.rv_f, self.rv_i,
                       self.env_f, self.env_i, self.gp, self.cats)

    def category_row(self, cat: VehicleCategory) -> int:
        """The row of ``cat`` in ``cats``: a category equal to a row's has that row; a new one is appended."""
        for row, known in enumerate(self.categories):
            if known == cat:
                return row
        self.categories.append(cat)
        self.cats = np.ascontiguousarray(np.vstack([self.cats, [category_fields(cat)]]), dtype=np.float64)
        self._pack()
        return len(self.categories) - 1

    @property
    def vehicle_capacity(self) -> int:
        return int(self.pv_f.shape[2])

    @property
    def record_capacity(self) -> int:
        return int(self.rc_f.shape[2])

    def ensure_capacity(self, vehicles: int = 0, records: int = 0) -> None:
        """Grow the arrays to hold at least ``vehicles`` per lane and ``records`` per lane (doubling)."""
        if vehicles <= self.pv_f.shape[2] and records <= self.rc_f.shape[2]:
            return
        if vehicles > self.vehicle_capacity:
            size = max(vehicles, 2 * self.vehicle_capacity)
            self.pv_f = _grown(self.pv_f, size)
            self.pv_i = _grown(self.pv_i, size)
        if records > self.record_capacity:
            size = max(records, 2 * self.record_capacity)
            self.rc_f = _grown(self.rc_f, size)
            self.rc_i = _grown(self.rc_i, size)
        self._pack()


def _grown(arr: NDArray[Any], size: int) -> NDArray[Any]:
    """``arr`` with its third axis zero-padded to ``size``."""
    out = np.zeros((*arr.shape[:2], size, *arr.shape[3:]), dtype=arr.dtype)
    out[:, :, :arr.shape[2]] = arr
    return out

