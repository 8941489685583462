"""The end-to-end audit of the limits the environments apply, against the simulator.

For random off-grid conditions of one category (speed, slope, load, surface) it compares

* the **truth**: the acceleration the validated simulator reaches at that speed in a full-throttle
  speed-up from standstill under those conditions (:func:`simulate_truths`), with
* the **bound the environments apply**: :meth:`envs.bounds.VehicleBound.upper_mps2` of a bound
  built exactly as the environments build it (:meth:`envs.bounds.VehicleBound.make` from a
  :class:`envs.accel_limits.LimitsRegistry` of the audited limits model), i.e. the same function
  the env step calls (:func:`score`).

The truth does not depend on the model: the conditions of a category are drawn and simulated once
and every audited model is scored on the same points.

The truth is the envelope of :mod:`dynamics.sim.envelope` of its run
(:func:`dynamics.sim.envelope.envelope_run`; the rule, and how a speed the run never reaches is
scored, are documented there): a speed past the vehicle's top or crawl speed under the conditions
has truth 0, and any bound above ``A_EPS_MPS2`` there is a violation, reported as its own row.
Speeds the envelope leaves unknown (NaN: above a run that ended on its time limit short of its
crawl speed) are unscored and counted as ``unscored``.

Relative errors are (bound - truth) / truth over the points with truth >= ``A_EPS_MPS2`` (the
same near-zero cut as Eq. 4's E). :func:`summarize` reports them per surface and over all points,
for the launch (v < ``LAUNCH_SPEED_MPS``) apart, and in three load bands around ¼, ½ and ¾ of the
category's payload (:func:`in_load_band`).

:func:`launch_curves` gives, for the fixed conditions of :data:`LAUNCH_CASES`, the truth and the
bound on a fine speed grid from standstill (the launch panel of :mod:`envs.audit_plot`).

:func:`audit_vehicle_file` runs the same audit for a user's vehicle and the coefficient file that
``maxaccel limits`` wrote for it (one file, every model it carries), with the bound built from that
file as the registry builds it (:class:`FileRegistry`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.limits import AccelerationLimits, load_model_limits
from dynamics.sim.envelope import envelope, envelope_run
from envs.accel_limits import Evaluator, LimitsRegistry, TablePlanes, grade_pct_to_slope_deg, scalar_evaluator
from envs.bounds import VehicleBound
from envs.categories import CATEGORIES, VehicleCategory

#: accelerations below this [m/s²] are left out of relative errors (as Eq. 4's E, docs/fitting.md)
A_EPS_MPS2 = 0.05
#: the surfaces drawn, with the peak friction coefficient the environments are configured with
#: (the Magic Formula peak D of each preset, dynamics.vehicle.surfaces)
SURFACES = ("dry_asphalt", "wet_asphalt", "snow", "ice")
#: "the launch": the speeds reported apart [m/s] (the fitted domains used to start at 2.6-4 m/s)
LAUNCH_SPEED_MPS = 4.0
#: the load bands reported apart, as fractions of the category's payload (the V3 target at
#: ¼, ½ and ¾ payload); a band holds the points within ``LOAD_BAND_HALF_WIDTH`` x payload of its centre
LOAD_BAND_FRACTIONS = (0.25, 0.5, 0.75)
#: half width of a load band [fraction of payload]: the three bands tile 12.5-87.5 % of payload
LOAD_BAND_HALF_WIDTH = 0.125


@dataclass(frozen=True)
class Condition:
    """One audited condition: category, speed [m/s], slope [deg], additional load [kg], surface."""

    category: str
    v_mps: float
    slope_deg: float
    load_kg: float
    surface: str


@dataclass(frozen=True)
class Truth:
    """A condition with its truth [m/s²] (NaN: unscored) and whether it is past top speed."""

    condition: Condition
    truth_mps2: float
    past_top_speed: bool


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


def vehicle_name(category: str, registry: Registry, cats: Mapping[str, VehicleCategory] = CATEGORIES) -> str:
    """The vehicle preset behind the coefficient file of ``category`` (its ``meta.vehicle``)."""
    return str(registry.limits(cats[category].limits_key).meta.get("vehicle"))


def draw_conditions(category: str, n: int, seed: int, registry: Registry,
                    cats: Mapping[str, VehicleCategory] = CATEGORIES, vehicle_ref: str | None = None
                    ) -> list[Condition]:
    """``n`` random conditions: speed uniform on [0, the vehicle's top speed on the flat], slope over
    the environments' grade range (the fitted slope domain), load over [0, payload], surface uniform;
    drawn from the stream (seed, index of the category in ``cats``), so categories do not share
    draws. ``vehicle_ref`` (a preset or file) is the vehicle, else the preset the file names."""
    import dynamics

    if n <= 0:
        raise ConfigError("--n", f"must be a positive number of conditions, got {n}")
    cat = cats[category]
    lim = registry.limits(cat.limits_key)
    vehicle = dynamics.load_vehicle(vehicle_ref or vehicle_name(category, registry, cats))
    v_top = dynamics.steady_top_speed_mps(vehicle, 0.0, 0.0)
    s_lo, s_hi = lim.domain("slope_deg")
    rng = np.random.default_rng([seed, sorted(cats).index(category)])  # each category its own stream
    return [
        Condition(category, float(rng.uniform(0.0, v_top)), float(rng.uniform(s_lo, s_hi)),
                  float(rng.uniform(0.0, cat.max_load_kg)), str(rng.choice(SURFACES)))
        for _ in range(n)
    ]


def _simulate_truth(args: tuple[str, Condition]) -> Truth:
    """Worker: the truth of one condition (one speed-up run)."""
    import dynamics

    name, cond = args
    vehicle = dynamics.load_vehicle(name)
    result = envelope_run(vehicle, cond.slope_deg, cond.load_kg, cond.surface)
    env = envelope(result.series, cond.v_mps, str(result.summary["stop_reason"]))
    return Truth(cond, math.nan if env.unknown[0] else float(env.a_mps2[0]), bool(env.past_top[0]))


def simulate_truths(category: str, n: int, seed: int, registry: Registry, *, workers: int = 1,
                    progress: bool = False, cats: Mapping[str, VehicleCategory] = CATEGORIES,
                    vehicle_ref: str | None = None) -> list[Truth]:
    """The truth of ``n`` random conditions of ``category`` (one speed-up run each; ``registry``
    names the vehicle, unless ``vehicle_ref`` gives it, and the slope domain, which every packaged
    model shares)."""
    from dynamics.parallel import map_with_progress

    name = vehicle_ref or vehicle_name(category, registry, cats)
    jobs = [(name, c) for c in draw_conditions(category, n, seed, registry, cats, name)]
    return map_with_progress(_simulate_truth, jobs, workers=workers, desc=f"audit {category}", progress=progress,
                             chunksize=8)


def env_bound_mps2(registry: Registry, cond: Condition, cats: Mapping[str, VehicleCategory] = CATEGORIES) -> float:
    """The upper bound [m/s²] an environment applies to a vehicle in ``cond``: the env's own function."""
    bound = VehicleBound.make(registry, cats[cond.category], cond.load_kg,  # type: ignore[arg-type]
                              surface_mu(cond.surface))
    return bound.upper_mps2(cond.v_mps, cond.slope_deg)


def score(truths: Iterable[Truth], registry: Registry, cats: Mapping[str, VehicleCategory] = CATEGORIES
          ) -> list[AuditPoint]:
    """Every truth with the bound the environments apply under ``registry``'s limits model."""
    return [AuditPoint(t.condition, t.truth_mps2, t.past_top_speed, env_bound_mps2(registry, t.condition, cats))
            for t in truths]


def load_band_key(fraction: float) -> str:
    """The report key of the load band around ``fraction`` of payload: ``"25_pct_payload"``."""
    return f"{round(100 * fraction)}_pct_payload"


def in_load_band(cond: Condition, fraction: float, cats: Mapping[str, VehicleCategory] = CATEGORIES) -> bool:
    """Whether the load of ``cond`` lies in the band around ``fraction`` of its category's payload:
    [fraction - h, fraction + h) x payload, h = :data:`LOAD_BAND_HALF_WIDTH` (half open, so the
    bands of :data:`LOAD_BAND_FRACTIONS` never share a point)."""
    share = cond.load_kg / cats[cond.category].max_load_kg
    return fraction - LOAD_BAND_HALF_WIDTH <= share < fraction + LOAD_BAND_HALF_WIDTH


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


def summarize(points: Sequence[AuditPoint], cats: Mapping[str, VehicleCategory] = CATEGORIES) -> dict[str, Any]:
    """Per surface (and ``all``): the figures of :func:`_scored`, the launch (v < LAUNCH_SPEED_MPS)
    apart, the load bands of :data:`LOAD_BAND_FRACTIONS` (``load_bands``, keyed by
    :func:`load_band_key`), and the points past top speed on the flat or uphill with a positive bound."""
    out: dict[str, Any] = {}
    for surface in (*SURFACES, "all"):
        pts = [p for p in points if surface in ("all", p.condition.surface)]
        past = [p for p in pts if p.past_top_speed and p.condition.slope_deg >= 0.0]
        out[surface] = {
            **_scored(pts),
            "launch": _scored(p for p in pts if p.condition.v_mps < LAUNCH_SPEED_MPS),
            "load_bands": {load_band_key(f): _scored(p for p in pts if in_load_band(p.condition, f, cats))
                           for f in LOAD_BAND_FRACTIONS},
            "past_top_speed_flat_or_uphill": len(past),
            "past_top_speed_positive_bound": sum(p.bound_mps2 > A_EPS_MPS2 for p in past),
            "unscored": sum(not math.isfinite(p.truth_mps2) for p in pts),
        }
    return out


@dataclass(frozen=True)
class LaunchCase:
    """A fixed launch condition: grade [%] (positive uphill), load [fraction of payload], surface."""

    label: str
    grade_pct: float
    load_fraction: float
    surface: str


#: the launch conditions of the audit figure
LAUNCH_CASES = (
    LaunchCase("flat, dry, empty", 0.0, 0.0, "dry_asphalt"),
    LaunchCase("+6 % grade, dry, full load", 6.0, 1.0, "dry_asphalt"),
    LaunchCase("flat, snow, empty", 0.0, 0.0, "snow"),
)
#: the speeds of a launch curve [m/s]: standstill to 8 m/s in 0.05 m/s steps
LAUNCH_CURVE_V_MPS = np.linspace(0.0, 8.0, 161)


@dataclass(frozen=True)
class LaunchCurve:
    """Truth and bounds of one category under one :class:`LaunchCase` at the speeds ``v_mps`` [m/s]:
    ``truth_mps2`` the simulator's envelope [m/s²] (0 past the top or crawl speed, NaN unknown),
    ``bounds_mps2`` the env's bound [m/s²] per limits model."""

    category: str
    case: LaunchCase
    v_mps: NDArray[np.float64]
    truth_mps2: NDArray[np.float64]
    bounds_mps2: Mapping[str, NDArray[np.float64]]


def launch_curves(category: str, registries: Mapping[str, LimitsRegistry],
                  v_mps: NDArray[np.float64] = LAUNCH_CURVE_V_MPS) -> list[LaunchCurve]:
    """One :class:`LaunchCurve` per :data:`LAUNCH_CASES` for ``category``: one speed-up each
    (:func:`dynamics.sim.envelope.envelope_run`, the full-throttle :func:`dynamics.simulate_speed_up`),
    its envelope (:func:`dynamics.sim.envelope.envelope`) and the env's bound under every model of
    ``registries`` (model name -> registry) at the speeds ``v_mps`` [m/s]."""
    import dynamics

    first = next(iter(registries.values()))
    vehicle = dynamics.load_vehicle(vehicle_name(category, first))
    curves = []
    for case in LAUNCH_CASES:
        slope_deg = grade_pct_to_slope_deg(case.grade_pct)
        load_kg = case.load_fraction * CATEGORIES[category].max_load_kg
        run = envelope_run(vehicle, slope_deg, load_kg, case.surface)
        truth = envelope(run.series, v_mps, str(run.summary["stop_reason"])).a_mps2
        bounds = {model: np.array([env_bound_mps2(reg, Condition(category, float(v), slope_deg, load_kg,
                                                                 case.surface)) for v in v_mps])
                  for model, reg in registries.items()}
        curves.append(LaunchCurve(category, case, np.asarray(v_mps, dtype=np.float64), truth, bounds))
    return curves


# ---------------------------------------------------------------------------------------------
# A user's vehicle: its own coefficient file (``maxaccel limits``)
# ---------------------------------------------------------------------------------------------


class FileRegistry:
    """The two methods of :class:`envs.accel_limits.LimitsRegistry` the bound uses (``limits``,
    ``evaluator``), for one coefficient file filed under its own category key: the evaluators are
    built as the registry builds them (:func:`envs.accel_limits.scalar_evaluator`, one
    :class:`envs.accel_limits.TablePlanes` per surface)."""

    def __init__(self, key: str, limits: AccelerationLimits) -> None:
        self.key, self._limits = key, limits
        self._planes: dict[float, TablePlanes] = {}

    def limits(self, key: str) -> AccelerationLimits:
        if key != self.key:
            raise ConfigError("category", f"this registry holds {self.key!r} only, not {key!r}")
        return self._limits

    def evaluator(self, key: str, load_kg: float, surface_mu: float = 1.0) -> Evaluator:
        lim = self.limits(key)
        planes = None
        if lim.table is not None:
            planes = self._planes.get(surface_mu)
            if planes is None:
                planes = self._planes[surface_mu] = TablePlanes(lim, surface_mu)
        return scalar_evaluator(lim, load_kg, surface_mu, planes)


#: what the audit asks of a registry: the packaged categories' or one user file's
Registry = LimitsRegistry | FileRegistry


def user_category(key: str, vehicle: Any) -> VehicleCategory:
    """The audit's category of a user's vehicle: its size and payload, filed under ``key``; the IDM
    and brake values of V1 (cars) or V3 (a tractor-semitrailer), which the upper bound does not use."""
    like = CATEGORIES["V3" if vehicle.trailer is not None else "V1"]
    length = float(vehicle.body.length_m) + (0.0 if vehicle.trailer is None else float(vehicle.trailer.length_m))
    return replace(like, name=key, description=f"user vehicle {vehicle.name}", length_m=length,
                               width_m=float(vehicle.body.width_m), max_load_kg=float(vehicle.payload_max_kg),
                               limits_key=key, base=like.name)


def audit_vehicle_file(vehicle_ref: str, limits_path: str, models: Sequence[str], n: int, seed: int, *,
                       workers: int = 1, progress: bool = False) -> dict[str, Any]:
    """The end-to-end audit of a user's coefficient file (``maxaccel limits``) against its vehicle
    ``vehicle_ref`` (a spec sheet or preset): ``n`` random conditions simulated once, scored under
    every model of ``models`` the file carries (:func:`dynamics.limits.load_model_limits`). The
    report has the shape of ``maxaccel audit-limits``' (models, categories, n, seed, and per model
    and category the figures of :func:`summarize`)."""
    import dynamics

    vehicle = dynamics.load_vehicle(vehicle_ref)
    limits = {model: load_model_limits(limits_path, model) for model in models}
    key = next(iter(limits.values())).category
    cats = {**CATEGORIES, key: user_category(key, vehicle)}
    registries = {model: FileRegistry(key, lim) for model, lim in limits.items()}
    truths = simulate_truths(key, n, seed, next(iter(registries.values())), workers=workers, progress=progress,
                             cats=cats, vehicle_ref=vehicle_ref)
    results = {model: {key: summarize(score(truths, reg, cats), cats)} for model, reg in registries.items()}
    return {"models": list(models), "categories": [key], "n": n, "seed": seed, "vehicle": vehicle.name,
            "limits_file": str(limits_path), "results": results}
