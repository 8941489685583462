"""Fuzzing coefficient files: whatever a file holds, loading it either gives a limit that is finite
and plausible everywhere, or one ConfigError; never another exception."""

from __future__ import annotations

import copy
import json
import math
from importlib import resources
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics.errors import ConfigError
from dynamics.files import parse_json
from dynamics.limits import PLAUSIBLE_A_MAX_MPS2, limits_from_dict

BASES = [json.loads(resources.files("dynamics.data").joinpath(name).read_text())
         for name in ("limits_v1.json", "limits_v3_loaded.json", "limits_v2_gear_spline.json")]

garbage = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12), st.text(max_size=5),
    st.floats(allow_nan=True, allow_infinity=True), st.lists(st.floats(allow_nan=True), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside ``doc``."""
    out = [prefix] if prefix else []
    if isinstance(doc, dict):
        for k, v in doc.items():
            out += _paths(v, (*prefix, k))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out += _paths(v, (*prefix, i))
    return out


@st.composite
def mutated_files(draw: st.DrawFn) -> dict[str, Any]:
    doc = copy.deepcopy(draw(st.sampled_from(BASES)))
    for _ in range(draw(st.integers(1, 4))):
        paths = _paths(doc)
        path = draw(st.sampled_from(paths))
        node = doc
        for key in path[:-1]:
            node = node[key]
        action = draw(st.sampled_from(["replace", "delete", "scale", "perturb"]))
        value = node[path[-1]]
        if action == "delete" and isinstance(node, dict):
            del node[path[-1]]
        elif action == "scale" and isinstance(value, int | float) and not isinstance(value, bool):
            node[path[-1]] = value * draw(st.sampled_from([-1.0, 0.0, 1e-9, 1e3, 1e300]))
        elif action == "perturb" and isinstance(value, float):
            node[path[-1]] = value + draw(st.floats(-5.0, 5.0))
        else:
            node[path[-1]] = draw(garbage)
    return doc


def _check(doc: dict[str, Any]) -> None:
    try:
        lim = limits_from_dict(doc, "fuzz.json")
    except ConfigError as err:
        assert "\n" not in str(err)
        return
    rng = np.random.default_rng(0)
    lo_v, hi_v = lim.domain("v_mps")
    lo_s, hi_s = lim.domain("slope_deg") if math.isfinite(lim.domain("slope_deg")[0]) else (0.0, 0.0)
    lo_m, hi_m = lim.domain("load_kg") if math.isfinite(lim.domain("load_kg")[0]) else (0.0, 0.0)
    n = 2000
    pad_v = 0.2 * (hi_v - lo_v)
    a = lim.a_max(rng.uniform(lo_v - pad_v, hi_v + pad_v, n), rng.uniform(lo_s, hi_s, n), rng.uniform(lo_m, hi_m, n))
    lo, hi = PLAUSIBLE_A_MAX_MPS2
    margin = 0.05 * (hi - lo)  # between the check's grid nodes a polynomial may overshoot a little
    assert np.isfinite(a).all() and a.min() >= lo - margin and a.max() <= hi + margin


@given(mutated_files())
def test_mutated_coefficient_files_load_plausibly_or_fail_in_one_line(doc: dict[str, Any]) -> None:
    _check(doc)


@pytest.mark.slow
@settings(parent=settings.get_profile("full"))
@given(mutated_files())
def test_mutated_coefficient_files_full(doc: dict[str, Any]) -> None:
    _check(doc)


@given(st.binary(max_size=200) | st.text(max_size=200))
def test_arbitrary_bytes_as_a_coefficient_file_fail_in_one_line(raw: bytes | str) -> None:
    text = raw.decode("utf-8", errors="replace") if isinstance(raw, bytes) else raw
    try:
        limits_from_dict(parse_json(text, "fuzz.json"), "fuzz.json")
    except ConfigError as err:
        assert "\n" not in str(err)
