"""Helpers of the user-category tests: a coefficient file of a vehicle of your own, and the bounds every maxaccel env
applies to it, set against the file evaluated by :mod:`dynamics.limits` (no env code on that side).

The bounds are read off each env as it steps with one simulation frame per policy step, so the bound of a step is
the bound at the speed before it: the highway-env envs' ``a_max_mps2`` of the ego (its info) and of every traffic
vehicle of the category; the fast departure env's ego ``a_max_mps2`` (info) and, for its priority traffic, the
compiled bound kernel on each vehicle's bound descriptor (what its frame loop calls).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dynamics.limits import AccelerationLimits

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "dynamics" / "data"
ENV_IDS = ("maxaccel/Intersection-v0", "maxaccel/HighwayFast-v0", "maxaccel/IntersectionDeparture-v0",
           "maxaccel/HighwayDeparture-v0")
HIGHWAY_FAMILY = ENV_IDS[:2]
#: per env: one simulation frame per policy step (the bound of a step is at the speed before it) and, in the
#: departure envs, 1200 veh/h per lane, so that the major road holds some ten vehicles
ONE_FRAME = {"maxaccel/Intersection-v0": {"simulation_frequency": 5, "policy_frequency": 5},
             "maxaccel/HighwayFast-v0": {"simulation_frequency": 5, "policy_frequency": 5},
             "maxaccel/IntersectionDeparture-v0": {"simulation_frequency": 10, "policy_frequency": 10,
                                                   "traffic_flow_vph": 1200.0},
             "maxaccel/HighwayDeparture-v0": {"simulation_frequency": 10, "policy_frequency": 10,
                                              "traffic_flow_vph": 1200.0}}


def _thinned(doc: dict[str, Any]) -> dict[str, Any]:
    """An envelope file on every second speed node and every fourth slope node (the domain's ends kept): a
    smaller file that loads faster, still a valid one."""
    table = doc["table"]
    a = np.asarray(doc["coefficients"])[::2, ::4]
    end = np.asarray(table["end_v_mps"])[::4]
    assert table["v_mps"][::2][-1] == table["v_mps"][-1] and table["slope_deg"][::4][-1] == table["slope_deg"][-1]
    return {**doc, "coefficients": a.tolist(),
            "table": {**table, "v_mps": table["v_mps"][::2], "slope_deg": table["slope_deg"][::4],
                      "end_v_mps": end.tolist()}}


def derived_limits_file(path: Path, name: str = "MYCAR", vehicle: str = "my_car", models: bool = True) -> Path:
    """A coefficient file laid out as ``maxaccel limits`` writes it (the envelope at the top level, Eq. 3 and
    gear_spline in its ``models`` section), made of the packaged V2 files (the envelope thinned out) filed under
    category ``name`` and vehicle ``vehicle`` (load domain 0-390 kg); ``models`` False: the envelope alone."""
    def renamed(file: str) -> dict[str, Any]:
        doc = json.loads((DATA / file).read_text())
        doc.update(category=name, vehicle=vehicle)
        return doc

    doc = _thinned(renamed("limits_v2_envelope.json"))
    if models:
        doc["models"] = {"eq3": renamed("limits_v2.json"), "gear_spline": renamed("limits_v2_gear_spline.json")}
    path.write_text(json.dumps(doc))
    return path


def file_bound(limits: AccelerationLimits, v_mps: float, grade_pct: float, load_kg: float, mu: float) -> float:
    """a_max [m/s²] of the file at speed ``v_mps``, grade ``grade_pct`` [%], load and friction, by dynamics.limits."""
    slope_deg = math.degrees(math.atan(grade_pct / 100.0))
    return float(limits.a_max(max(v_mps, 0.0), slope_deg, load_kg, mu))


def _action(env: Any, env_id: str) -> Any:
    if env_id in HIGHWAY_FAMILY:
        return env.action_space.sample()
    return np.array([1.0], dtype=np.float32)  # full throttle: the ego speeds up through the file's speeds


def bound_pairs(env: Any, env_id: str, name: str, limits: AccelerationLimits, mu: float, steps: int
                ) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """(ego pairs, traffic pairs) of (bound the env applied, the file's a_max at the same speed, grade and load) over
    ``steps`` steps of ``env`` (reset already, its ego and traffic of category ``name``)."""
    u = env.unwrapped
    ego_pairs: list[tuple[float, float]] = []
    traffic_pairs: list[tuple[float, float]] = []
    env.action_space.seed(0)
    if env_id == "maxaccel/IntersectionDeparture-v0":
        return _fast_departure_pairs(env, env_id, name, limits, mu, steps)
    for _ in range(steps):
        vehicles = list(u.road.vehicles)
        before = {id(v): float(v.speed) for v in vehicles}
        ego = u.controlled_vehicles[0]
        _, _, terminated, truncated, info = env.step(_action(env, env_id))
        assert info["ego_category"] == name
        ego_pairs.append((float(ego.a_max_mps2), file_bound(limits, before[id(ego)], ego.grade_pct,
                                                            ego.bound.load_kg, mu)))
        for v in vehicles:
            bound = getattr(v, "bound", None)
            if v is ego or bound is None or bound.category.name != name or v.crashed:
                continue
            traffic_pairs.append((float(v.a_max_mps2), file_bound(limits, before[id(v)], v.grade_pct, bound.load_kg,
                                                                  mu)))
        if terminated or truncated:
            break
    return ego_pairs, traffic_pairs


def _fast_departure_pairs(env: Any, env_id: str, name: str, limits: AccelerationLimits, mu: float, steps: int
                          ) -> tuple[list[tuple[float, float]], list[tuple[float, float]]]:
    """:func:`bound_pairs` of the fast departure env: its ego's info, its traffic's compiled bounds."""
    from envs.departure.bound_tables import upper_mps2
    from envs.departure.state import BFILE, BK0, BK1, BKIND, BW, CAT, LOAD, N, V

    core = env.unwrapped._core
    ego_pairs, traffic_pairs = [], []
    v_before = 0.0  # the ego starts at rest
    for _ in range(steps):
        _, _, terminated, truncated, info = env.step(_action(env, env_id))
        assert info["ego_category"] == name
        ego_pairs.append((info["a_max_mps2"], file_bound(limits, v_before, info["grade_pct"], info["ego_load_kg"], mu)))
        v_before = info["speed_mps"]
        state = core.state
        bank_f, bank_i = core.bank.arrays()
        for k in range(2):
            pf, pg = state.pv_f[0, k], state.pv_i[0, k]
            for i in range(int(state.ln_i[0, k, N])):
                if state.categories[int(pg[i, CAT])].name != name:
                    continue
                got = upper_mps2(bank_f, bank_i, int(pg[i, BKIND]), int(pg[i, BFILE]), int(pg[i, BK0]),
                                 int(pg[i, BK1]), float(pf[i, BW]), float(pf[i, V]), 0.0, math.nan)
                traffic_pairs.append((float(got), file_bound(limits, float(pf[i, V]), 0.0, float(pf[i, LOAD]), mu)))
        if terminated or truncated:
            break
    return ego_pairs, traffic_pairs


def assert_pairs_equal(pairs: list[tuple[float, float]], what: str) -> None:
    """Every pair equal to 1e-9 m/s² (the scalar and compiled evaluators against the library, envs.accel_limits)."""
    assert pairs, f"no {what} bound was checked"
    got, expected = np.asarray(pairs).T
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9, err_msg=what)
