"""Beyond the paper: the tabulated envelope model of a_max(v, slope, load, surface).

The model is the simulator's own envelope (:mod:`dynamics.sim.envelope`) on a full-factorial grid
of speed-up runs — slopes × loads × surfaces (a grid file, ``configs/sweeps/*_envelope.yaml``) —
read at speeds every ``v_step_mps`` from standstill, and interpolated in between:

* **speed:** linearly, on a grid fine enough (0.25 m/s) that the upshift drops stay sharp;
* **slope:** linearly in the slope angle; at a fixed speed and gear, a changes with g·sin α;
* **load:** linearly in 1 / (m_0 + m_d), with m_0 the vehicle's mass without load: at a fixed speed
  the net force hardly depends on the load, so a ∝ 1 / (m_0 + m_d);
* **surface:** linearly in the peak friction coefficient μ between the surface presets (dry 1.0,
  wet 0.82, snow 0.3, ice 0.1; dynamics.vehicle.surfaces), clamped to the presets' range; where
  traction limits, a grows with μ.

**Past the top or crawl speed** of a run, where full throttle cannot accelerate, the table holds
the run's last acceleration continued linearly (its slope over the last ``EXTRAPOLATE_MPS`` of
valid speeds) and capped at 0, so that interpolation between a run that still accelerates and
one that no longer can crosses zero near the crawl speed instead of holding a positive value.
A run that ended on its time limit (a car creeping up a snowy upgrade, or stuck on it) is
continued the same way above its last speed. Above the grid's highest speed queries are clamped
to the last column, whose values are <= 0 where the runs had reached their top speed.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.limits import FileProvenance, coefficient_file
from dynamics.sim.envelope import envelope

#: speed step of the table [m/s]
V_STEP_MPS = 0.25
#: past top speed the envelope continues with the slope of its last this many m/s of valid speeds
EXTRAPOLATE_MPS = 2.0
#: lowest value the past-top continuation takes [m/s²] (a vehicle well above its crawl speed)
PAST_TOP_FLOOR_MPS2 = -3.0
#: a run is simulated for at most this long [s]
T_MAX_S = 300.0


@dataclass(frozen=True)
class EnvelopeTable:
    """a [m/s²] on the grid ``v_mps`` × ``slope_deg`` × ``load_kg`` × ``surface_mu`` (axes in that
    order), of a vehicle of mass ``mass_kg`` without load (the m_0 of the load axis)."""

    v_mps: NDArray[np.float64]
    slope_deg: NDArray[np.float64]
    load_kg: NDArray[np.float64]
    surface_mu: NDArray[np.float64]
    a_mps2: NDArray[np.float64]
    mass_kg: float
    surfaces: tuple[str, ...]

    def to_limits_dict(self, provenance: FileProvenance, errors: dict[str, Any] | None = None) -> dict[str, Any]:
        """The coefficient file of this table (basis ``"table"``, see :mod:`dynamics.limits`)."""
        axes = [("v_mps", "m/s", self.v_mps), ("slope_deg", "deg", self.slope_deg), ("load_kg", "kg", self.load_kg)]
        variables = [{"name": n, "unit": u, "domain": [float(x[0]), float(x[-1])], "center": 0.0, "scale": 1.0}
                     for n, u, x in axes]
        body = {
            "variables": variables,
            "degrees": [1, 1, 1],
            "table": {
                "v_mps": self.v_mps.tolist(), "slope_deg": self.slope_deg.tolist(), "load_kg": self.load_kg.tolist(),
                "surface_mu": self.surface_mu.tolist(), "surfaces": list(self.surfaces), "mass_kg": self.mass_kg,
                "load_axis": "inverse_mass",
            },
            "coefficients": np.round(self.a_mps2, 5).tolist(),
        }
        return coefficient_file("table", body, errors or {}, provenance)


def _past_top(v_grid: NDArray[np.float64], a: NDArray[np.float64], past: NDArray[np.bool_]) -> NDArray[np.float64]:
    """``a`` with the past-top entries replaced by the capped linear continuation (module docstring)."""
    out = a.copy()
    reached = np.flatnonzero(~past & np.isfinite(a))
    if not past.any() or reached.size < 2:
        out[past] = 0.0
        return out
    last = reached[-1]
    tail = reached[v_grid[reached] >= v_grid[last] - EXTRAPOLATE_MPS]
    slope = np.polyfit(v_grid[tail], a[tail], 1)[0] if tail.size >= 2 else 0.0
    cont = a[last] + min(slope, 0.0) * (v_grid[past] - v_grid[last])
    out[past] = np.clip(np.minimum(cont, 0.0), PAST_TOP_FLOOR_MPS2, 0.0)
    return out


def _column(job: tuple[str, float, float, str, NDArray[np.float64]]) -> NDArray[np.float64]:
    """Worker: the envelope of one run on the speed grid."""
    import dynamics

    vehicle_ref, slope_deg, load_kg, surface, v_grid = job
    vehicle = dynamics.load_vehicle(vehicle_ref)
    run = dynamics.simulate_speed_up(vehicle, slope_deg=slope_deg, load_kg=load_kg, surface=surface, t_max_s=T_MAX_S)
    env = envelope(run.series, v_grid, str(run.summary["stop_reason"]))
    # a run that ended on its time limit still crept on (or was stuck, as a car on a snowy 10 %
    # upgrade): above its last speed it is continued like a run past its top speed
    return _past_top(v_grid, env.a_mps2, env.past_top | env.unknown)


def build_table(vehicle_ref: str, slopes_deg: Sequence[float], loads_kg: Sequence[float], surfaces: Sequence[str],
                *, v_max_mps: float, workers: int = 1, progress: bool = False) -> EnvelopeTable:
    """Simulate every (slope, load, surface) of the grid and tabulate the envelopes (one run each)."""
    from tqdm import tqdm

    import dynamics
    from dynamics.vehicle.surfaces import get_surface

    vehicle = dynamics.load_vehicle(vehicle_ref)
    if not (math.isfinite(v_max_mps) and v_max_mps > 0):
        raise ConfigError("v_max_mps", f"must be a positive speed, got {v_max_mps!r}")
    v_grid = np.arange(0.0, v_max_mps + V_STEP_MPS / 2, V_STEP_MPS)
    mus = [float(get_surface(s).d) for s in surfaces]
    order = np.argsort(mus)
    surfaces = [surfaces[i] for i in order]
    jobs = [(vehicle_ref, float(s), float(m), surf, v_grid)
            for s, m, surf in itertools.product(slopes_deg, loads_kg, surfaces)]
    bar = tqdm(total=len(jobs), desc=f"envelope {vehicle.name}", unit="run", disable=not progress)
    cols: list[NDArray[np.float64]] = []
    if workers <= 1:
        for job in jobs:
            cols.append(_column(job))
            bar.update(1)
    else:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for col in pool.map(_column, jobs, chunksize=4):
                cols.append(col)
                bar.update(1)
    bar.close()
    grid = np.array(cols).reshape(len(slopes_deg), len(loads_kg), len(surfaces), v_grid.size)
    return EnvelopeTable(v_grid, np.asarray(slopes_deg, float), np.asarray(loads_kg, float),
                         np.asarray(sorted(mus), float), np.transpose(grid, (3, 0, 1, 2)),
                         float(vehicle.mass_without_load_kg), tuple(surfaces))
