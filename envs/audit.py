"""The end-to-end audit of the limits the environments apply, against the simulator.

For random off-grid conditions of one category (speed, slope, load, surface) it compares

* the **truth**: the acceleration the validated simulator reaches at that speed in a full-throttle
  speed-up from standstill under those conditions (:func:`truth_mps2`), with
* the **bound the environments apply**: :meth:`envs.bounds.VehicleBound.upper_mps2` of a bound
  built exactly as the environments build it (:meth:`envs.bounds.VehicleBound.make` from a
  :class:`envs.accel_limits.LimitsRegistry`), i.e. the same function the env step calls.

The truth is the envelope of :mod:`dynamics.sim.envelope` (the rule, and how a speed the run
never reaches is scored, are documented there): a speed past the vehicle's top or crawl speed
under the conditions has truth 0, and any bound above ``A_EPS_MPS2`` there is a violation,
reported as its own row. Speeds above a run that ended on its time limit are unscored.

Relative errors are (bound - truth) / truth over the points with truth >= ``A_EPS_MPS2`` (the
same near-zero cut as Eq. 4's E).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from dynamics.sim.envelope import envelope
from envs.accel_limits import LimitsRegistry
from envs.bounds import VehicleBound
from envs.categories import CATEGORIES

#: accelerations below this [m/s²] are left out of relative errors (as Eq. 4's E, docs/fitting.md)
A_EPS_MPS2 = 0.05
#: the surfaces drawn, with the peak friction coefficient the environments are configured with
#: (the Magic Formula peak D of each preset, dynamics.vehicle.surfaces)
SURFACES = ("dry_asphalt", "wet_asphalt", "snow", "ice")
#: "the launch": the speeds reported apart [m/s] (the fitted domains used to start at 2.6-4 m/s)
LAUNCH_SPEED_MPS = 4.0
#: a run is simulated for at most this long [s]; speeds it has not reached by then are unscored
T_MAX_S = 300.0


@dataclass(frozen=True)
class Condition:
    """One audited condition: category, speed [m/s], slope [deg], additional load [kg], surface."""

    category: str
    v_mps: float
    slope_deg: float
    load_kg: float
    surface: str


@dataclass(frozen=True)
class AuditPoint:
    """A condition with its truth [m/s²] (NaN: unscored), whether it is past top speed, and the bound [m/s²]."""

    condition: Condition
    truth_mps2: float
    past_top_speed: bool
    bound_mps2: float


def surface_mu(surface: str) -> float:
    """Peak friction coefficient [-] of a surface preset (its Magic Formula D)."""
    from dynamics.vehicle.surfaces import get_surface

    return float(get_surface(surface).d)


def draw_conditions(category: str, n: int, seed: int, registry: LimitsRegistry) -> list[Condition]:
    """``n`` random conditions: speed uniform on [0, the vehicle's top speed on the flat], slope over
    the environments' grade range (the fitted slope domain), load over [0, payload], surface uniform."""
    import dynamics

    if n <= 0:
        raise ConfigError("--n", f"must be a positive number of conditions, got {n}")
    cat = CATEGORIES[category]
    lim = registry.limits(cat.limits_key)
    vehicle = dynamics.load_vehicle(str(lim.meta.get("vehicle")))
    v_top = dynamics.steady_top_speed_mps(vehicle, 0.0, 0.0)
    s_lo, s_hi = lim.domain("slope_deg")
    rng = np.random.default_rng(seed)
    return [
        Condition(category, float(rng.uniform(0.0, v_top)), float(rng.uniform(s_lo, s_hi)),
                  float(rng.uniform(0.0, cat.max_load_kg)), str(rng.choice(SURFACES)))
        for _ in range(n)
    ]


def _simulate_truth(args: tuple[str, Condition]) -> tuple[float, bool]:
    """Worker: the truth of one condition (one speed-up run)."""
    import dynamics

    vehicle_name, cond = args
    vehicle = dynamics.load_vehicle(vehicle_name)
    result = dynamics.simulate_speed_up(vehicle, slope_deg=cond.slope_deg, load_kg=cond.load_kg,
                                        surface=cond.surface, t_max_s=T_MAX_S)
    env = envelope(result.series, cond.v_mps, str(result.summary["stop_reason"]))
    return (math.nan if env.unknown[0] else float(env.a_mps2[0])), bool(env.past_top[0])


def env_bound_mps2(registry: LimitsRegistry, cond: Condition) -> float:
    """The upper bound [m/s²] an environment applies to a vehicle in ``cond``: the env's own function."""
    bound = VehicleBound.make(registry, CATEGORIES[cond.category], cond.load_kg, surface_mu(cond.surface))
    return bound.upper_mps2(cond.v_mps, cond.slope_deg)


def run_audit(category: str, n: int, seed: int, registry: LimitsRegistry, *, workers: int = 1,
              progress: bool = False) -> list[AuditPoint]:
    """Audit ``n`` random conditions of ``category`` (one speed-up run each)."""
    from tqdm import tqdm

    conditions = draw_conditions(category, n, seed, registry)
    vehicle_name = str(registry.limits(CATEGORIES[category].limits_key).meta.get("vehicle"))
    jobs = [(vehicle_name, c) for c in conditions]
    bar = tqdm(total=len(jobs), desc=f"audit {category}", unit="run", disable=not progress)
    if workers <= 1:
        truths = []
        for job in jobs:
            truths.append(_simulate_truth(job))
            bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            truths = []
            for out in pool.map(_simulate_truth, jobs, chunksize=8):
                truths.append(out)
                bar.update(1)
    bar.close()
    return [AuditPoint(c, t, past, env_bound_mps2(registry, c)) for c, (t, past) in zip(conditions, truths,
                                                                                       strict=True)]


def _worst(points: Sequence[AuditPoint], rel: np.ndarray) -> dict[str, Any] | None:
    if not points:
        return None
    i = int(np.argmax(rel))
    p = points[i]
    return {"over_pct": float(100 * rel[i]), "truth_mps2": p.truth_mps2, "bound_mps2": p.bound_mps2,
            **asdict(p.condition)}


def _scored(points: Iterable[AuditPoint]) -> dict[str, Any]:
    """Relative-error figures of points with a truth >= A_EPS_MPS2."""
    pts = [p for p in points if not p.past_top_speed and math.isfinite(p.truth_mps2) and p.truth_mps2 >= A_EPS_MPS2]
    if not pts:
        return {"N": 0}
    rel = np.array([(p.bound_mps2 - p.truth_mps2) / p.truth_mps2 for p in pts])
    return {
        "N": len(pts),
        "mean_abs_rel_pct": float(100 * np.mean(np.abs(rel))),
        "p95_abs_rel_pct": float(100 * np.percentile(np.abs(rel), 95)),
        "over_10pct_share_pct": float(100 * np.mean(rel > 0.10)),
        "worst_over": _worst(pts, rel),
    }


def summarize(points: Sequence[AuditPoint]) -> dict[str, Any]:
    """Per surface (and ``all``): the figures of :func:`_scored`, the launch (v < LAUNCH_SPEED_MPS)
    apart, and the points past top speed on the flat or uphill with a positive bound."""
    out: dict[str, Any] = {}
    for surface in (*SURFACES, "all"):
        pts = [p for p in points if surface in ("all", p.condition.surface)]
        past = [p for p in pts if p.past_top_speed and p.condition.slope_deg >= 0.0]
        out[surface] = {
            **_scored(pts),
            "launch": _scored(p for p in pts if p.condition.v_mps < LAUNCH_SPEED_MPS),
            "past_top_speed_flat_or_uphill": len(past),
            "past_top_speed_positive_bound": sum(p.bound_mps2 > A_EPS_MPS2 for p in past),
            "unscored": sum(not math.isfinite(p.truth_mps2) for p in pts),
        }
    return out
