"""Priority-road arrivals of ``maxaccel/IntersectionDeparture-v0``: who enters a major lane, and when.

Headways (front to front) are shifted exponential with mean 3600 / flow and at least
``TrafficParams.min_headway_s``, Cowan's M3 arrival model (a Poisson process thinned by a minimum
headway). At reset each lane is pre-placed from its downstream end upstream at headways of that
process (with the waits the entry rule below imposes, :func:`populate_lane`); during
the episode a due arrival enters at the upstream end as soon as it has its IDM desired gap
s0 + v T to the last vehicle, at that vehicle's speed if slower than its own desired speed (it waits
upstream otherwise, and later arrivals queue behind it; :func:`spawn_lane`). So the configured flow is
the demand: the lane carries it while it is below the IDM lane capacity (about 1 440 veh/h with the
default mix at 13.89 m/s, docs/envs.md); above it the arrivals queue upstream and the lane runs at capacity.

Each lane draws from its own generator, a child of the episode generator spawned at reset
(:func:`child_generators`): every arrival's attributes are drawn once, in arrival order, together with
its headway, and kept while it waits upstream. So the same episode seed gives every lane the same
sequence of vehicles and arrival times whatever the ego does (it only shifts when a waiting vehicle
enters), the lanes are independent of each other, and the simulation frequency changes an arrival's
time by at most a frame. Since a lane's draws depend on nothing but its generator, they are made ahead,
in Python, as *records* (:meth:`PriorityArrivals.draw_records`: attributes, bound descriptor and headway of
each arrival in arrival order, in the arrays of :mod:`envs.departure.state`), and the compiled frame loop
takes them in turn; the env draws more before a step whenever fewer than :data:`RECORD_MARGIN` are left.

Categories and loads come from the traffic mix, desired speeds are spread around the priority
desired speed (trucks, V3 and user categories built on it, a little slower), reaction times are uniform in
:data:`envs.departure.traffic.REACTION_TIME_RANGE_S`. With ``inattentive_share`` p > 0 each drawn
vehicle is inattentive with probability p (:data:`envs.departure.traffic.INATTENTIVE_REACTION_TIME_RANGE_S`,
:data:`envs.departure.traffic.INATTENTIVE_MAX_DECEL_MPS2`); those draws come from a generator spawned
from the lane's generator, one uniform for the flag and one for the reaction time per drawn
vehicle whatever p, so the main stream (and with it every vehicle, speed and headway) is the same for
every p and the inattentive vehicles at a share are a subset of those at any larger share.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from envs.categories import CategoryChoice, VehicleCategory
from envs.departure.bound_tables import load_terms
from envs.departure.jit import kernel
from envs.departure.road import LANES, MAJOR_LENGTH_M
from envs.departure.state import (
    C_LEN,
    C_S0,
    C_T,
    EXHAUSTED,
    HASUP,
    LEFT,
    LEN,
    NEXT_T,
    NREC,
    PRE_U,
    R_CAT,
    R_ENTERED,
    R_FILE,
    R_H,
    R_INATT,
    R_KIND,
    R_LOAD,
    R_REACT,
    R_V0,
    UP,
    WHEAD,
    BatchState,
    N,
    S,
    V,
)
from envs.departure.traffic import (
    INATTENTIVE_REACTION_TIME_RANGE_S,
    REACTION_TIME_RANGE_S,
    STOCK_TRAFFIC_ACC_MPS2,
    TrafficParams,
    append_vehicle,
    level_lower_mps2,
)

#: a lane gets more records before a policy step when at most this many are drawn beyond its upcoming arrival: a
#: step lasts at most 1 s (``policy_frequency`` >= 1 Hz) and headways are at least 1 s
#: (``TrafficParams.min_headway_s``), so at most two arrivals come due in one step, each taking the next record
#: (the kernel flags a shortfall, :data:`envs.departure.state.EXHAUSTED`, and the core raises)
RECORD_MARGIN = 2
#: records drawn at a time when a lane needs more
RECORD_CHUNK = 4
#: outcomes of :func:`populate_lane`
PLACED, NEED_RECORDS, NEED_ROOM = range(3)
#: the shipped category whose vehicles (and those of the user categories built on it) drive at
#: ``TrafficParams.truck_speed_factor`` of the desired speed
TRUCK_BASE = "V3"
#: (bound kind, file) of a category's priority vehicles under an episode's traffic limits
#: (:meth:`envs.departure.bound_tables.BoundBank.file`)
BoundFile = tuple[int, int]


@dataclass(frozen=True)
class Arrival:
    """One drawn priority vehicle before it enters."""

    category: VehicleCategory
    load_kg: float
    desired_speed_mps: float
    reaction_time_s: float
    inattentive: bool = False


def draw_arrival(rng: np.random.Generator, side_rng: np.random.Generator | None, mix: CategoryChoice,
                 params: TrafficParams, desired_speed_mps: float, inattentive_share: float) -> Arrival:
    """One priority arrival's attributes: category and load from ``mix``, desired speed uniform within
    ±``params.desired_speed_spread`` (trucks × ``truck_speed_factor``), reaction time uniform on
    :data:`~envs.departure.traffic.REACTION_TIME_RANGE_S` (from ``rng``, in that order); with a ``side_rng`` two
    more numbers from it: inattentive with probability ``inattentive_share``, then reacting after a time uniform
    on :data:`~envs.departure.traffic.INATTENTIVE_REACTION_TIME_RANGE_S`. The one rule of both departure envs."""
    cat, load = mix.sample(rng)
    spread = params.desired_speed_spread
    v0 = desired_speed_mps * float(rng.uniform(1.0 - spread, 1.0 + spread))
    if cat.base_name == TRUCK_BASE:
        v0 *= params.truck_speed_factor
    react = float(rng.uniform(*REACTION_TIME_RANGE_S))
    if side_rng is None:
        return Arrival(cat, load, v0, react)
    flag, slow = side_rng.uniform(size=2)
    if flag >= inattentive_share:
        return Arrival(cat, load, v0, react)
    lo, hi = INATTENTIVE_REACTION_TIME_RANGE_S
    return Arrival(cat, load, v0, lo + float(slow) * (hi - lo), inattentive=True)


def draw_headway_s(rng: np.random.Generator, params: TrafficParams, flow_vph: float) -> float:
    """A headway [s], front to front: shifted exponential with mean 3600 / ``flow_vph`` and shift
    ``params.min_headway_s`` (Cowan's M3)."""
    h_min = params.min_headway_s
    mean = 3600.0 / flow_vph
    return h_min + float(rng.exponential(max(mean - h_min, 0.1)))


def child_generators(rng: np.random.Generator, n: int) -> list[np.random.Generator]:
    """``n`` independent generators derived from ``rng`` without drawing from it: spawned children
    (``Generator.spawn``), or, for a generator without a seed sequence, its bit generator jumped ahead
    1, 2, ... n times."""
    try:
        return rng.spawn(n)
    except TypeError:  # no SeedSequence behind rng
        bits = rng.bit_generator
        return [np.random.Generator(bits.jumped(k + 1)) for k in range(n)]  # type: ignore[attr-defined]


class LaneStream:
    """The arrival process of one major lane: its generators and its place in the episode's arrays.

    ``rng`` draws, per arrival and in arrival order, its attributes and then its headway behind the
    arrival before; ``side_rng`` (None at ``inattentive_share`` 0) its inattention."""

    def __init__(self, rng: np.random.Generator, side_rng: np.random.Generator | None, state: BatchState, b: int,
                 lane: int) -> None:
        self.rng, self.side_rng = rng, side_rng
        self._state, self._b, self._lane = state, b, lane

    @property
    def next_arrival_s(self) -> float:
        """Arrival time of the upcoming arrival [s] (inf: none)."""
        ln = self._state.ln_i[self._b, self._lane]
        return float(self._state.ln_f[self._b, self._lane, NEXT_T]) if ln[HASUP] else math.inf


class PriorityArrivals:
    """Draws the priority vehicles of one episode ``b`` of ``state`` (see module docstring).

    ``rng``: the episode generator; each lane's stream is a child of it (:func:`child_generators`, drawing
    nothing from it), so the lanes are independent of each other and of the ego. The vehicles' bounds follow
    the episode's traffic limits: ``bound_file(category)`` gives their kind and file, which each record carries
    (None: stock limits). ``inattentive_share``: probability [-] that a drawn driver is inattentive."""

    def __init__(self, rng: np.random.Generator, mix: CategoryChoice, desired_speed_mps: float, flow_vph: float,
                 params: TrafficParams, inattentive_share: float, state: BatchState, b: int,
                 n_lanes: int = len(LANES), bound_file: Callable[[VehicleCategory], BoundFile] | None = None) -> None:
        self.mix = mix
        #: per category of the mix: its row in the batch's category table, truck, and its bound's (kind, file)
        self._rows = [state.category_row(cat) for cat in mix.categories]
        self._trucks = [cat.base_name == TRUCK_BASE for cat in mix.categories]
        self._files = [(0, 0) if bound_file is None else bound_file(cat) for cat in mix.categories]
        self.desired_speed_mps = desired_speed_mps
        self.flow_vph = flow_vph  #: arrivals per hour and lane [veh/h]
        self.params = params
        self.inattentive_share = inattentive_share
        self._state, self._b = state, b
        #: per lane index: its arrival process (the inattention draws only at a share > 0)
        self.streams = [LaneStream(child, child_generators(child, 1)[0] if inattentive_share > 0.0 else None,
                                   state, b, k)
                        for k, child in enumerate(child_generators(rng, n_lanes))]

    def pending(self, lane: Any) -> int:
        """The number of arrivals due that wait upstream of ``lane`` (a lane view or its index)."""
        k = lane if isinstance(lane, int) else lane.lane
        ln = self._state.ln_i[self._b, k]
        return int(ln[UP] - ln[WHEAD])

    def entered(self, lane: int) -> list[Arrival]:
        """The arrivals that entered lane ``lane`` this episode (pre-placed or spawned), in order."""
        f, g = self._state.rc_f[self._b, lane], self._state.rc_i[self._b, lane]
        n = int(self._state.ln_i[self._b, lane, NREC])
        cats = self._state.categories
        return [Arrival(cats[int(g[r, R_CAT])], float(f[r, R_LOAD]), float(f[r, R_V0]),
                        float(f[r, R_REACT]), bool(g[r, R_INATT])) for r in range(n) if g[r, R_ENTERED]]

    def _draw(self, stream: LaneStream) -> Arrival:
        """One arrival's attributes from ``stream`` (:meth:`draw_records` draws the same numbers, faster)."""
        return draw_arrival(stream.rng, stream.side_rng, self.mix, self.params, self.desired_speed_mps,
                            self.inattentive_share)

    def _headway_s(self, stream: LaneStream) -> float:
        """A headway [s], front to front (:func:`draw_headway_s`)."""
        return draw_headway_s(stream.rng, self.params, self.flow_vph)

    def start(self) -> None:
        """Draw each lane's first placement offset (with a positive flow) and clear its records."""
        for k, stream in enumerate(self.streams):
            ln = self._state.ln_i[self._b, k]
            ln[NREC] = 0
            ln[HASUP] = 0
            if self.flow_vph > 0.0:
                self._state.ln_f[self._b, k, PRE_U] = float(stream.rng.uniform(0.0, 0.3))

    def draw_records(self, lane: int, count: int) -> None:
        """Draw ``count`` more arrivals of lane ``lane`` into its records: per arrival the numbers of :meth:`_draw`
        and then of :meth:`_headway_s`, in that order from the same generators (``Generator.choice`` with ``p`` as
        numpy computes it, a search of the cumulative shares for one uniform; ``uniform(lo, hi)`` as
        lo + (hi - lo) x ``random()``; tests/envs/test_departure_vector.py checks both)."""
        if self.flow_vph <= 0.0:
            return
        state, b = self._state, self._b
        n = int(state.ln_i[b, lane, NREC])
        state.ensure_capacity(records=n + count)
        stream = self.streams[lane]
        random, exponential, side = stream.rng.random, stream.rng.exponential, stream.side_rng
        names, cdf, loads = mix_table(self.mix)
        rows, trucks, files = self._rows, self._trucks, self._files
        p = self.params
        v_lo, v_hi = 1.0 - p.desired_speed_spread, 1.0 + p.desired_speed_spread
        r_lo, r_hi = REACTION_TIME_RANGE_S
        i_lo, i_hi = INATTENTIVE_REACTION_TIME_RANGE_S
        h_min, share = p.min_headway_s, self.inattentive_share
        scale = max(3600.0 / self.flow_vph - h_min, 0.1)
        floats, ints = [], []
        for _ in range(count):
            i = 0 if len(names) == 1 else bisect.bisect_right(cdf, random())
            lo, hi = loads[i]
            load = lo if lo == hi else lo + (hi - lo) * random()
            v0 = self.desired_speed_mps * (v_lo + (v_hi - v_lo) * random())
            if trucks[i]:
                v0 *= p.truck_speed_factor
            react = r_lo + (r_hi - r_lo) * random()
            inattentive = 0
            if side is not None:
                flag, slow = side.random(), side.random()
                if flag < share:
                    react, inattentive = i_lo + slow * (i_hi - i_lo), 1
            floats.append((load, v0, react, h_min + exponential(scale)))
            ints.append((rows[i], inattentive, 0, *files[i]))
        state.rc_f[b, lane, n:n + count] = floats
        state.rc_i[b, lane, n:n + count] = ints
        state.ln_i[b, lane, NREC] = n + count


def sample_choice(choice: CategoryChoice, rng: np.random.Generator) -> tuple[VehicleCategory, float]:
    """(category, load [kg]) of ``choice``: the numbers :meth:`envs.categories.CategoryChoice.sample` draws from
    ``rng`` (its ``Generator.choice`` as a search of the cumulative shares for one uniform, :func:`mix_table`)."""
    names, cdf, loads = mix_table(choice)
    i = 0 if len(names) == 1 else bisect.bisect_right(cdf, rng.random())
    lo, hi = loads[i]
    return choice.categories[i], (lo if lo == hi else lo + (hi - lo) * rng.random())


#: the mix tables made so far, by the id of their mix (kept with it, so that the id stays its own)
_MIX_TABLES: dict[int, tuple[CategoryChoice, tuple[tuple[str, ...], list[float], list[tuple[float, float]]]]] = {}


def mix_table(mix: CategoryChoice) -> tuple[tuple[str, ...], list[float], list[tuple[float, float]]]:
    """The mix's category names, cumulative shares (as ``Generator.choice`` computes them from its ``p``) and load
    ranges [kg]; made once per mix object."""
    entry = _MIX_TABLES.get(id(mix))
    if entry is None or entry[0] is not mix:
        cdf = np.asarray(mix.probabilities, dtype=np.float64).cumsum()
        cdf /= cdf[-1]
        if len(_MIX_TABLES) > 256:
            _MIX_TABLES.clear()
        entry = _MIX_TABLES[id(mix)] = (mix, (mix.names, cdf.tolist(), [(d.low_kg, d.high_kg) for d in mix.loads]))
    return entry[1]


# ---------------------------------------------------------------- kernels
# ``pf``, ``pg``: an episode's priority vehicles (lane, vehicle, field); ``ln``, ``lf``: its lanes; ``rcf``, ``rcg``:
# its arrival records (lane, record, field) (:mod:`envs.departure.state`)
@kernel
def add_from_record(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], rcf: NDArray[np.float64],
                    rcg: NDArray[np.int64], k: int, cats: NDArray[np.float64], ei: NDArray[np.int64],
                    bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], r: int, s_m: float, v_mps: float,
                    surface_mu: float) -> None:
    """Let arrival record ``r`` of lane ``k`` enter it with its centre at ``s_m`` [m] and speed ``v_mps`` [m/s], with
    the bound of its category under the episode's traffic limits (the record's kind and file)."""
    cat = rcg[k, r, R_CAT]
    kind, file = rcg[k, r, R_KIND], rcg[k, r, R_FILE]
    k0, k1, w = load_terms(bank_f, bank_i, kind, file, rcf[k, r, R_LOAD])
    lo = level_lower_mps2(cats, kind, cat, surface_mu, STOCK_TRAFFIC_ACC_MPS2)
    append_vehicle(pf, pg, ln, k, cats, s_m, v_mps, cat, rcf[k, r, R_LOAD], rcf[k, r, R_V0], rcf[k, r, R_REACT],
                   rcg[k, r, R_INATT], lo, kind, file, k0, k1, w, r)
    rcg[k, r, R_ENTERED] = 1


@kernel
def _queue_at_entry(ln: NDArray[np.int64], lf: NDArray[np.float64], rcf: NDArray[np.float64], k: int, r: int,
                    arrival_s: float) -> bool:
    """From record ``r`` of lane ``k``, the first vehicle not placed, and its arrival time ``arrival_s`` [s]: the
    arrivals due by now (time 0) wait upstream, the first later one is the upcoming one. False if the records ran
    out."""
    ln[k, WHEAD] = r
    while arrival_s <= 0.0:
        r += 1
        if r >= ln[k, NREC]:
            return False
        arrival_s += rcf[k, r, R_H]
    ln[k, UP], ln[k, HASUP] = r, 1
    lf[k, NEXT_T] = arrival_s
    return True


@kernel
def populate_lane(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], lf: NDArray[np.float64],
                  rcf: NDArray[np.float64], rcg: NDArray[np.int64], k: int, cats: NDArray[np.float64],
                  ei: NDArray[np.int64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], has_flow: bool,
                  surface_mu: float) -> int:
    """Pre-place lane ``k`` from the downstream end upstream, as the arrival process would have left it. Returns
    :data:`PLACED`, or :data:`NEED_RECORDS` / :data:`NEED_ROOM` (the lane is then incomplete: draw more records or
    grow the vehicle arrays, and call again).

    Going upstream is going forward in entry time: vehicle k enters the lane at
    e_k = max(a_k, e_(k-1) + m_k / v_k), a_k its arrival time, m_k the least front-to-front spacing
    (length ahead + IDM desired gap) at its speed v_k, and stands v_k (e_k - e_(k-1)) behind its
    predecessor. Its wait w_k = e_k - a_k follows Lindley's recursion w_k = max(0, w_(k-1) + m_k / v_k - h_k),
    h_k the drawn headway, from an empty queue at the downstream end. The first vehicle not placed
    and those after it are the lane's waiting and upcoming arrivals (:func:`_queue_at_entry`)."""
    ln[k, N], ln[k, LEFT], ln[k, WHEAD], ln[k, UP], ln[k, HASUP] = 0, 0, 0, 0, 0
    lf[k, NEXT_T] = math.inf
    rcg[k, :, R_ENTERED] = 0
    if not has_flow:
        return PLACED
    front_prev = MAJOR_LENGTH_M * (1.0 + lf[k, PRE_U])
    length_prev, v_prev, wait_s = 0.0, math.inf, 0.0
    for r in range(ln[k, NREC]):
        cat = rcg[k, r, R_CAT]
        length = cats[cat, C_LEN]
        v = min(rcf[k, r, R_V0], v_prev)
        headway_s = rcf[k, r, R_H]
        least_m = length_prev + (cats[cat, C_S0] + v * cats[cat, C_T])
        front = front_prev - max(least_m, v * (headway_s - wait_s))
        wait_s = max(0.0, wait_s + least_m / v - headway_s)
        if front - length < 0.0:
            placed = _queue_at_entry(ln, lf, rcf, k, r, (length - front) / max(v, 1.0) - wait_s)
            return PLACED if placed else NEED_RECORDS
        if front < MAJOR_LENGTH_M:
            if ln[k, N] >= pf.shape[1]:
                return NEED_ROOM
            add_from_record(pf, pg, ln, rcf, rcg, k, cats, ei, bank_f, bank_i, r, front - 0.5 * length, v,
                            surface_mu)
            v_prev = v
        front_prev, length_prev = front, length
    return NEED_RECORDS


@kernel
def spawn_lane(pf: NDArray[np.float64], pg: NDArray[np.int64], ln: NDArray[np.int64], lf: NDArray[np.float64],
               rcf: NDArray[np.float64], rcg: NDArray[np.int64], k: int, cats: NDArray[np.float64],
               ei: NDArray[np.int64], bank_f: NDArray[np.float64], bank_i: NDArray[np.int64], t_s: float,
               surface_mu: float) -> None:
    """At time ``t_s`` [s]: queue the arrivals due on lane ``k``, and let the first waiting one enter if it has room
    (its IDM desired gap to the last vehicle, at that vehicle's speed if slower).

    Every arrival was drawn once, in order; arrival times are the lane's own (the frame only decides when a
    due arrival is seen)."""
    while ln[k, HASUP] and t_s >= lf[k, NEXT_T]:
        if ln[k, UP] + 1 >= ln[k, NREC]:
            ei[EXHAUSTED] = 1
            break
        ln[k, UP] += 1
        lf[k, NEXT_T] += rcf[k, ln[k, UP], R_H]
    if ln[k, WHEAD] >= ln[k, UP]:
        return
    r = ln[k, WHEAD]
    cat = rcg[k, r, R_CAT]
    v = rcf[k, r, R_V0]
    n = ln[k, N]
    if n:
        last_rear = pf[k, n - 1, S] - 0.5 * pf[k, n - 1, LEN]
        v = min(v, pf[k, n - 1, V])
        if last_rear - cats[cat, C_LEN] < cats[cat, C_S0] + v * cats[cat, C_T]:
            return  # no room yet: the arrival waits upstream, the ones after it behind it
    if n >= pf.shape[1]:
        return  # no room in the arrays (grown between steps, never reached by a 300 m lane)
    add_from_record(pf, pg, ln, rcf, rcg, k, cats, ei, bank_f, bank_i, r, 0.5 * cats[cat, C_LEN], v, surface_mu)
    ln[k, WHEAD] = r + 1
