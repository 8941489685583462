"""SUMO export: the vType tables follow the fitted a_max, and a real SUMO run (eclipse-sumo / libsumo
from PyPI) accelerates a vehicle of the exported type from standstill along a_max within 5 %.

The packaged coefficient files (dynamics/data/limits_v*.json, real sweeps) are used; no synthetic
fixture is needed while they exist."""

from __future__ import annotations

import os
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.export.sumo import (
    PROFILE_TOL_ABS_MPS2,
    PROFILE_TOL_REL,
    SlopeClassSwitcher,
    build_profile,
    classify_slope,
    edge_slopes_from_net,
    make_vtypes,
    routes_xml,
    slope_classes,
)
from dynamics.limits import load_limits

#: agreement required between SUMO's achieved acceleration and the fitted a_max: 5 %,
#: which is larger than SUMO's documented deviation for this set-up (linear interpolation of the
#: table, bounded here by PROFILE_TOL_REL = 0.5 %, and one explicit update per step).
SUMO_TOL_REL = 0.05
#: accelerations below this are excluded from relative errors (as the fit's own E_pct, a_eps 0.05 m/s²)
A_EPS_MPS2 = 0.05
BINS_DEG = (-6.0, -2.0, 2.0, 6.0)


@pytest.mark.parametrize(("category", "load_kg", "slope_deg"),
                         [("V1", 0.0, 0.0), ("V1", 440.0, 4.0), ("V2", 200.0, -4.0), ("V3", 24925.0, 0.0),
                          ("V3", 0.0, 6.0), ("V3-loaded", 0.0, 2.0)])
def test_profile_interpolates_the_fit_within_tolerance(category: str, load_kg: float, slope_deg: float) -> None:
    lim = load_limits(category)
    p = build_profile(lim, slope_deg, load_kg)
    v = np.linspace(0.0, p.max_speed_mps, 2001)
    table = np.interp(v, p.speeds_mps, p.accels_mps2)
    fit = np.maximum(lim.a_max(v, slope_deg, load_kg), 0.0)
    # rounding of the written numbers (1e-4 m/s², 1e-3 m/s) adds at most ~1e-3 m/s²
    assert np.all(np.abs(table - fit) <= np.maximum(PROFILE_TOL_REL * fit, PROFILE_TOL_ABS_MPS2) + 2e-3)
    assert all(a >= 0 for a in p.accels_mps2) and list(p.speeds_mps) == sorted(set(p.speeds_mps))
    assert p.accels_mps2[-1] == 0.0 or p.max_speed_mps == pytest.approx(lim.domain("v_mps")[1])
    if p.accels_mps2[-1] == 0.0:  # maxSpeed is the balance speed where a_max reaches 0
        assert abs(float(lim.a_max(p.max_speed_mps, slope_deg, load_kg))) < 0.02


def test_vtype_xml_has_equal_length_lists_and_category_body() -> None:
    vts = make_vtypes(load_limits("V3"), 24925.0, slope_classes(bins_deg=BINS_DEG))
    root = ET.fromstring(routes_xml(vts, sigma=0.0))
    types = root.findall("vType")
    assert [t.get("id") for t in types] == [v.type_id for v in vts] and len(types) == 3
    for t in types:
        assert len(t.get("speedTable", "").split()) == len(t.get("maxAccelProfile", "").split())
        assert (t.get("length"), t.get("width"), t.get("vClass"), t.get("sigma")) == ("16.5", "2.55", "trailer", "0")
        assert float(t.get("accel", "0")) >= max(float(a) for a in t.get("maxAccelProfile", "").split())
    # steeper class: lower acceleration at every speed and a lower balance speed
    a = [np.interp(10.0, v.profile.speeds_mps, v.profile.accels_mps2) for v in vts]
    assert a[0] > a[1] > a[2] and vts[2].profile.max_speed_mps < vts[1].profile.max_speed_mps


def test_slope_classes_and_classification() -> None:
    classes = slope_classes(bins_deg=BINS_DEG)
    assert [c.slope_deg for c in classes] == [-4.0, 0.0, 4.0]
    assert [classify_slope(s, classes).index for s in (-9.0, -2.0, 1.99, 2.0, 5.0, 9.0)] == [0, 1, 1, 2, 2, 2]
    assert slope_classes() == slope_classes(slope_deg=0.0)
    for bad in ([1.0], [2.0, 1.0], [0.0, 0.0]):
        with pytest.raises(ConfigError):
            slope_classes(bins_deg=bad)
    with pytest.raises(ConfigError):
        slope_classes(slope_deg=1.0, bins_deg=[0.0, 2.0])


@pytest.mark.parametrize(("category", "load_kg", "bins"),
                         [("V1", 441.0, None), ("V1", -1.0, None), ("V3", 0.0, (0.0, 20.0))])
def test_out_of_domain_input_is_a_config_error(category: str, load_kg: float, bins: Any) -> None:
    with pytest.raises(ConfigError):
        make_vtypes(load_limits(category), load_kg, slope_classes(bins_deg=bins))


def test_cli_writes_file_and_reports_errors_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from agents.cli import main

    out = tmp_path / "v1.rou.xml"
    assert main(["export-sumo", "--category", "V1", "--load-kg", "200", "--slope-deg", "3", "--out", str(out)]) == 0
    assert ET.parse(out).getroot().find("vType").get("id") == "V1_m200_s+3.0"  # type: ignore[union-attr]
    assert main(["export-sumo", "--category", "V9", "--load-kg", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "category" in err[0]


_NET = """<net version="1.20">
  <edge id=":j_0" function="internal"><lane id=":j_0_0" shape="0,0 1,0"/></edge>
  <edge id="flat" from="a" to="b"><lane id="flat_0" shape="0,0 100,0"/></edge>
  <edge id="up" from="c" to="d"><lane id="up_0" shape="0,0,0 50,0,2.5 100,0,5"/></edge>
  <edge id="down" from="e" to="f"><lane id="down_0" shape="0,0,10 100,0,0"/></edge>
</net>"""


def test_edge_slopes_from_a_net_file(tmp_path: Path) -> None:
    net = tmp_path / "n.net.xml"
    net.write_text(_NET)
    s = edge_slopes_from_net(net)
    assert set(s) == {"flat", "up", "down"}
    assert s["flat"] == 0.0 and s["up"] == pytest.approx(np.degrees(np.arctan(0.05)))
    assert s["down"] == pytest.approx(-np.degrees(np.arctan(0.1)))


def test_switcher_retypes_only_family_members() -> None:
    vts = make_vtypes(load_limits("V1"), 0.0, slope_classes(bins_deg=BINS_DEG))

    class FakeVehicles:
        def __init__(self) -> None:
            self.types = {"a": vts[1].type_id, "b": "other"}
            self.slopes = {"a": 3.0, "b": 3.0}

        def getIDList(self) -> list[str]:  # noqa: N802
            return list(self.types)

        def getSlope(self, vid: str) -> float:  # noqa: N802
            return self.slopes[vid]

        def getTypeID(self, vid: str) -> str:  # noqa: N802
            return self.types[vid]

        def setType(self, vid: str, tid: str) -> None:  # noqa: N802
            self.types[vid] = tid

    fake = FakeVehicles()
    sw = SlopeClassSwitcher(fake, vts)
    sw.step()
    sw.step()
    assert fake.types == {"a": vts[2].type_id, "b": "other"} and sw.switches == 1


# ---------------------------------------------------------------- real SUMO run

EDGE_LEN_M = 12000.0
STEP_S = 0.5
SIM_S = 200.0


def _sumo_bin(name: str) -> str:
    sumo = pytest.importorskip("sumo", reason="SUMO not installed: pip install 'eclipse-sumo>=1.23,<2'")
    path = Path(sumo.SUMO_HOME) / "bin" / name
    if not path.exists():
        pytest.skip(f"eclipse-sumo package has no {name} binary at {path}")
    return str(path)


def _build_net(tmp: Path) -> Path:
    """Five parallel straight 12 km single-lane edges: three flat, two at +5 % (2.86°)."""
    rise = 0.05 * EDGE_LEN_M
    nodes, edges = ["<nodes>"], ["<edges>"]
    for i, (name, dz) in enumerate([("flat1", 0), ("flat2", 0), ("flat3", 0), ("up1", rise), ("up2", rise)]):
        y = 50.0 * i
        nodes += [f'<node id="{name}_a" x="0" y="{y}" z="0"/>',
                  f'<node id="{name}_b" x="{EDGE_LEN_M}" y="{y}" z="{dz}"/>']
        edges.append(f'<edge id="{name}" from="{name}_a" to="{name}_b" numLanes="1" speed="70"/>')
    (tmp / "n.nod.xml").write_text("\n".join([*nodes, "</nodes>"]))
    (tmp / "n.edg.xml").write_text("\n".join([*edges, "</edges>"]))
    net = tmp / "n.net.xml"
    env = {**os.environ, "SUMO_HOME": str(Path(_sumo_bin("netconvert")).parents[1])}
    subprocess.run([_sumo_bin("netconvert"), "--node-files", str(tmp / "n.nod.xml"), "--edge-files",
                    str(tmp / "n.edg.xml"), "-o", str(net), "--no-warnings"], check=True, capture_output=True,
                   env=env, timeout=60)
    return net


def run_sumo_launch(tmp: Path) -> dict[str, Any]:
    """Run SUMO once; return the exported vTypes and per-vehicle (t, v, a, slope, type) records."""
    libsumo = pytest.importorskip("libsumo", reason="libsumo not installed: pip install 'libsumo>=1.23,<2'")
    net = _build_net(tmp)
    classes = slope_classes(bins_deg=BINS_DEG)
    v1 = make_vtypes(load_limits("V1"), 200.0, classes)
    v3 = make_vtypes(load_limits("V3"), 24925.0, classes)
    v1e = make_vtypes(load_limits("V1"), 0.0, classes)  # the switcher's own family (only V1_switch uses it)
    vehicles = {  # vehicle -> (edge, vType)
        "V1_flat": ("flat1", v1[1]), "V3_flat": ("flat2", v3[1]),
        "V1_up4_on_up": ("up1", v1[2]), "V1_up4_on_flat": ("flat3", v1[2]),
        "V1_switch": ("up2", v1e[1]),
    }
    extra = [f'    <vehicle id="{vid}" type="{vt.type_id}" depart="0" departPos="0" departSpeed="0" '
             f'speedFactor="1"><route edges="{edge}"/></vehicle>\n' for vid, (edge, vt) in vehicles.items()]
    rou = tmp / "t.rou.xml"
    rou.write_text(routes_xml([*v1, *v3, *v1e], sigma=0.0, extra=extra))
    os.environ.setdefault("SUMO_HOME", str(Path(_sumo_bin("sumo")).parents[1]))
    libsumo.start([_sumo_bin("sumo"), "-n", str(net), "-r", str(rou), "--step-length", str(STEP_S),
                   "--no-step-log", "true", "--no-warnings", "true", "--default.speeddev", "0"])
    try:
        version = libsumo.getVersion()[1]
        switcher = SlopeClassSwitcher(libsumo.vehicle, v1e)
        rec: dict[str, list[tuple[float, float, float, float, str]]] = {v: [] for v in vehicles}
        for _ in range(int(SIM_S / STEP_S)):
            libsumo.simulationStep()
            t = libsumo.simulation.getTime()
            for vid in libsumo.vehicle.getIDList():
                rec[vid].append((t, libsumo.vehicle.getSpeed(vid), libsumo.vehicle.getAcceleration(vid),
                                 libsumo.vehicle.getSlope(vid), libsumo.vehicle.getTypeID(vid)))
            if t >= 1.0:  # V1_switch departs with the flat-class type, then the switcher re-types it
                switcher.step()
    finally:
        libsumo.close()
    return {"version": version, "vehicles": vehicles, "records": rec, "v1": v1, "v3": v3, "v1e": v1e}


def agreement(records: list[tuple[float, float, float, float, str]], vt: Any, category: str) -> dict[str, float]:
    """Achieved SUMO acceleration a_k = (v_k − v_{k−1})/Δt against the fitted a_max at the speed at the
    start of the step (SUMO's update: v_k = min(v_{k−1} + Δt·profile(v_{k−1}), maxSpeed)); steps capped
    by maxSpeed and a_max < A_EPS_MPS2 are excluded. Also against a_max at the mid-step speed."""
    lim = load_limits(category)
    v = np.array([r[1] for r in records])
    a = np.array([r[2] for r in records])
    v0, v1, ak = v[:-1], v[1:], a[1:]
    ref = lim.a_max(v0, vt.slope_class.slope_deg, vt.load_kg)
    mid = lim.a_max(0.5 * (v0 + v1), vt.slope_class.slope_deg, vt.load_kg)
    use = (v1 < vt.profile.max_speed_mps - 1e-6) & (ref > A_EPS_MPS2)
    rel = np.abs(ak[use] - ref[use]) / ref[use]
    rel_mid = np.abs(ak[use] - mid[use]) / mid[use]
    return {"n": int(use.sum()), "v_max_mps": float(v.max()), "max_rel": float(rel.max()),
            "mean_rel": float(rel.mean()), "max_abs_mps2": float(np.abs(ak[use] - ref[use]).max()),
            "max_rel_midstep": float(rel_mid.max()), "max_speed_mps": vt.profile.max_speed_mps}


@pytest.fixture(scope="module")
def sumo_run(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    return run_sumo_launch(tmp_path_factory.mktemp("sumo"))


def test_sumo_launch_follows_a_max_within_5_percent(sumo_run: dict[str, Any]) -> None:
    for vid, category in (("V1_flat", "V1"), ("V3_flat", "V3"), ("V1_up4_on_up", "V1")):
        _, vt = sumo_run["vehicles"][vid]
        res = agreement(sumo_run["records"][vid], vt, category)
        print(f"SUMO {sumo_run['version']} {vid}: {res}")
        assert res["n"] > 30, res
        assert res["max_rel"] <= SUMO_TOL_REL, (vid, res)
        # it really accelerated up to (close to) the balance speed of its class
        assert res["v_max_mps"] > 0.95 * vt.profile.max_speed_mps, (vid, res)


def test_sumo_profile_ignores_edge_slope(sumo_run: dict[str, Any]) -> None:
    """The same vType accelerates identically on a +5 % edge and on a flat edge: SUMO (Krauss) does not
    apply slope to maxAccelProfile, hence one vType per slope class."""
    up, flat = sumo_run["records"]["V1_up4_on_up"], sumo_run["records"]["V1_up4_on_flat"]
    assert up[5][3] == pytest.approx(np.degrees(np.arctan(0.05)), abs=0.01) and flat[5][3] == 0.0
    assert np.allclose([r[1] for r in up], [r[1] for r in flat], atol=1e-9)


def test_switcher_moves_vehicle_to_its_slope_class_in_sumo(sumo_run: dict[str, Any]) -> None:
    rec = sumo_run["records"]["V1_switch"]
    assert rec[0][4] == sumo_run["v1e"][1].type_id and rec[-1][4] == sumo_run["v1e"][2].type_id
