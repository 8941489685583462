"""Coefficient files are validated in full: a file that could switch the limit off, or give an
implausible one, is refused with one line naming the field."""

from __future__ import annotations

import copy
import json
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from dynamics.errors import ConfigError
from dynamics.limits import PACKAGED_FILES, PLAUSIBLE_A_MAX_MPS2, limits_from_dict, load_limits

PACKAGED = sorted(p.name for p in resources.files("dynamics.data").iterdir() if p.name.endswith(".json"))


def _doc(name: str = "limits_v1.json") -> dict[str, Any]:
    return json.loads(resources.files("dynamics.data").joinpath(name).read_text())


@pytest.mark.parametrize("name", PACKAGED)
def test_every_packaged_file_loads_and_is_plausible_on_its_domain(name: str) -> None:
    lim = limits_from_dict(_doc(name), name)
    v = np.linspace(*lim.domain("v_mps"), 50)
    a = lim.a_max(v, 0.0, 0.0)
    assert np.isfinite(a).all() and PLAUSIBLE_A_MAX_MPS2[0] <= a.min() and a.max() <= PLAUSIBLE_A_MAX_MPS2[1]


def _set(doc: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


def _constant(a_mps2: float) -> dict[str, Any]:
    doc = _doc()
    doc["degrees"] = [0, 0, 0]
    doc["coefficients"] = [[[a_mps2]]]
    return doc


BAD_CASES = {
    "NaN center": (_set(_doc(), ("variables", 0, "center"), float("nan")), "center"),
    "infinite center": (_set(_doc(), ("variables", 0, "center"), float("inf")), "center"),
    "tiny scale": (_set(_doc(), ("variables", 0, "scale"), 1e-300), "scale"),
    "zero scale": (_set(_doc(), ("variables", 1, "scale"), 0.0), "scale"),
    "huge coefficient": (_set(_doc(), ("coefficients", 0, 0, 0), 1e308), "coefficients"),
    "NaN coefficient": (_set(_doc(), ("coefficients", 1, 0, 1), float("nan")), "coefficients"),
    "constant -50": (_constant(-50.0), "coefficients"),
    "constant 1e6": (_constant(1e6), "coefficients"),
    "duplicated variable": (_set(_doc(), ("variables", 1, "name"), "v_mps"), "variables"),
    "swapped names": (_set(_set(_doc(), ("variables", 0, "name"), "slope_deg"), ("variables", 1, "name"), "v_mps"),
                      "variables"),
    "wrong unit": (_set(_doc(), ("variables", 2, "unit"), "t"), "unit"),
    "missing domain": (_set(_doc(), ("variables", 0, "domain"), None), "domain"),
    "3-element domain": (_set(_doc(), ("variables", 0, "domain"), [0, 10, 20]), "domain"),
    "reversed domain": (_set(_doc(), ("variables", 0, "domain"), [55.0, 4.0]), "domain"),
    "negative speeds": (_set(_doc(), ("variables", 0, "domain"), [-10.0, 55.0]), "domain"),
    "string domain": (_set(_doc(), ("variables", 0, "domain"), ["0", "55"]), "domain"),
    "ragged coefficients": (_set(_doc(), ("coefficients", 0), [[1.0, 2.0], [3.0]]), "coefficients"),
    "string coefficient": (_set(_doc(), ("coefficients", 0, 0, 0), "0.5"), "coefficients"),
    "shape mismatch": (_set(_doc(), ("degrees",), [5, 1, 1]), "coefficients"),
    "degree count": (_set(_doc(), ("degrees",), [6, 1]), "degrees"),
    "bool degree": (_set(_doc(), ("degrees",), [6, True, 1]), "degrees"),
    "category with a path": (_set(_doc(), ("category",), "../V1"), "category"),
    "no speed axis": (_set(_doc(), ("variables", 0, "name"), "load_kg"), "variables"),
    "spline knots NaN": (_set(_doc("limits_v1_gear_spline.json"), ("spline", "knots", 3), float("nan")), "knots"),
    "spline m0 negative": (_set(_doc("limits_v1_gear_spline.json"), ("spline", "m0_kg"), -5.0), "m0_kg"),
    "spline degree 0": (_set(_doc("limits_v1_gear_spline.json"), ("spline", "degree"), 0), "degree"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_coefficient_files_are_refused_with_one_line(case: str) -> None:
    doc, field = BAD_CASES[case]
    with pytest.raises(ConfigError, match=field) as err:
        limits_from_dict(doc, "limits.json")
    assert "\n" not in str(err.value)


def test_bad_files_on_disk_are_one_line(tmp_path: Path) -> None:
    nan_file = tmp_path / "nan.json"
    nan_file.write_text(json.dumps(_set(_doc(), ("variables", 0, "center"), float("nan"))))  # writes NaN
    assert "NaN" in nan_file.read_text()
    (tmp_path / "latin1.json").write_bytes(b'{"schema": "maxaccel.limits", "vehicle": "Citro\xebn"}')
    (tmp_path / "deep.json").write_text("[" * 10_000 + "]" * 10_000)
    for name, problem in (("nan.json", "NaN"), ("latin1.json", "not UTF-8"), ("deep.json", "nested deeper")):
        with pytest.raises(ConfigError, match=problem):
            load_limits(tmp_path / name)
    with pytest.raises(ConfigError, match="is a folder"):
        load_limits(tmp_path)


def test_packaged_categories_load_by_name() -> None:
    for key in PACKAGED_FILES:
        assert load_limits(key).category == key.split(":")[0]  # "V1:envelope" is a V1 file
