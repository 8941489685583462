"""Traffic-mix presets: the share of each vehicle category in traffic, from published statistics.

The presets live in ``dynamics/data/traffic_mix.yaml``, package data, so they load from an installed wheel
as from the source tree (``MAXACCEL_TRAFFIC_MIX`` overrides the path). The environments take a preset by
name as config ``traffic_mix`` (:func:`envs.categories.parse_traffic_mix`). Format::

    presets:
      <name>:
        description: <text>
        quantity: vehicle_km | share
        unit: <text>                        # of the values, e.g. "million vehicle-km"
        vehicle_km:                         # with quantity vehicle_km; or `shares:` with quantity share
          <category>: {value: <number >= 0>, source: <text>}
          ...
        car_split:                          # required when a `cars` entry is given
          diesel_share: {value: <0…1>, source: <text>}

Categories are :data:`CATEGORIES` (V1 petrol car, V2 diesel car, V3 articulated HGV, N1 van, N3
two-axle rigid lorry, M3 bus) and ``cars``, which is split into V1 and V2 by ``car_split``. With
``quantity: share`` the values must sum to 1 (within :data:`SHARE_TOLERANCE`); vehicle-km are
normalised. Every value needs a non-empty ``source``. A bad file is one line: :class:`ConfigError`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from dynamics.errors import ConfigError
from dynamics.files import load_yaml

#: the vehicle categories a preset assigns shares to
CATEGORIES = ("V1", "V2", "V3", "N1", "N3", "M3")
#: an entry that stands for all cars, split into V1 (petrol) and V2 (diesel) by ``car_split``
CARS = "cars"
#: |sum of shares − 1| allowed for ``quantity: share`` (published shares are rounded)
SHARE_TOLERANCE = 1e-3
_PRESET_KEYS = {"description", "quantity", "unit", "vehicle_km", "shares", "car_split"}
_VALUE_KEYS = {"value", "source"}


#: the packaged presets file (package data of ``dynamics``, pyproject.toml)
PACKAGED_PRESETS = Path(__file__).resolve().parent / "data" / "traffic_mix.yaml"


def default_presets_path() -> Path:
    """The presets file: ``MAXACCEL_TRAFFIC_MIX``, else the packaged :data:`PACKAGED_PRESETS`."""
    override = os.environ.get("MAXACCEL_TRAFFIC_MIX")
    return Path(override) if override else PACKAGED_PRESETS


def load_traffic_mix_presets(path: str | os.PathLike[str] | None = None) -> dict[str, dict[str, float]]:
    """Every preset of the file ``path`` (default :func:`default_presets_path`) as ``{name: {category:
    share}}``: shares of :data:`CATEGORIES` that sum to 1. Raises ConfigError for a bad file."""
    p = default_presets_path() if path is None else Path(path)
    data = load_yaml(p, "traffic_mix")
    if not isinstance(data, Mapping) or set(data) != {"presets"}:
        raise ConfigError("traffic_mix", f"{p.name}: must be a mapping with the one key 'presets'")
    presets = data["presets"]
    if not isinstance(presets, Mapping) or not presets:
        raise ConfigError("traffic_mix.presets", "must be a non-empty mapping of preset name to preset")
    return {str(name): preset_shares(preset, f"traffic_mix.presets.{name}") for name, preset in presets.items()}


def traffic_mix(name: str, path: str | os.PathLike[str] | None = None) -> dict[str, float]:
    """The shares of the preset ``name`` (see :func:`load_traffic_mix_presets`)."""
    presets = load_traffic_mix_presets(path)
    if name not in presets:
        raise ConfigError("traffic_mix", f"unknown preset {name!r}; known: {', '.join(sorted(presets))}")
    return presets[name]


def preset_shares(preset: Any, field: str) -> dict[str, float]:
    """Validated shares ``{category: share}`` (summing to 1) of one preset mapping (module doc)."""
    if not isinstance(preset, Mapping):
        raise ConfigError(field, "must be a mapping")
    unknown = set(preset) - _PRESET_KEYS
    if unknown:
        raise ConfigError(f"{field}.{sorted(map(str, unknown))[0]}", f"unknown key; allowed: {sorted(_PRESET_KEYS)}")
    quantity = preset.get("quantity")
    if quantity not in ("vehicle_km", "share"):
        raise ConfigError(f"{field}.quantity", f"must be 'vehicle_km' or 'share', got {quantity!r}")
    key = "vehicle_km" if quantity == "vehicle_km" else "shares"
    if key not in preset or ("shares" if key == "vehicle_km" else "vehicle_km") in preset:
        raise ConfigError(f"{field}.{key}", f"quantity {quantity} needs '{key}' (and not the other value block)")
    values = _values(preset[key], f"{field}.{key}")
    if CARS in values:
        diesel = _diesel_share(preset.get("car_split"), f"{field}.car_split")
        cars = values.pop(CARS)
        values["V1"] = values.get("V1", 0.0) + cars * (1.0 - diesel)
        values["V2"] = values.get("V2", 0.0) + cars * diesel
    elif "car_split" in preset:
        raise ConfigError(f"{field}.car_split", f"splits a '{CARS}' entry, but the preset has none")
    total = sum(values.values())
    if total <= 0.0:
        raise ConfigError(f"{field}.{key}", "the values sum to 0")
    if quantity == "share" and abs(total - 1.0) > SHARE_TOLERANCE:
        raise ConfigError(f"{field}.{key}", f"shares sum to {total:.6g}, not 1 (tolerance {SHARE_TOLERANCE:g})")
    return {cat: values.get(cat, 0.0) / total for cat in CATEGORIES}


def _values(block: Any, field: str) -> dict[str, float]:
    """``{category: value}`` of a value block, every entry ``{value: >= 0, source: text}``."""
    if not isinstance(block, Mapping) or not block:
        raise ConfigError(field, "must be a non-empty mapping of category to {value, source}")
    out: dict[str, float] = {}
    for cat, entry in block.items():
        if cat not in (*CATEGORIES, CARS):
            raise ConfigError(f"{field}.{cat}", f"unknown category; known: {', '.join((*CATEGORIES, CARS))}")
        out[str(cat)] = _sourced_number(entry, f"{field}.{cat}", 0.0, math.inf)
    return out


def _diesel_share(block: Any, field: str) -> float:
    """The ``car_split.diesel_share`` value (0…1) with its source."""
    if not isinstance(block, Mapping) or set(block) != {"diesel_share"}:
        raise ConfigError(field, "a 'cars' entry needs car_split: {diesel_share: {value, source}}")
    return _sourced_number(block["diesel_share"], f"{field}.diesel_share", 0.0, 1.0)


def _sourced_number(entry: Any, field: str, lo: float, hi: float) -> float:
    """The finite number ``entry['value']`` in [lo, hi], with a non-empty ``entry['source']`` text."""
    if not isinstance(entry, Mapping) or set(entry) != _VALUE_KEYS:
        raise ConfigError(field, "must be a mapping {value: <number>, source: <text>}")
    value, source = entry["value"], entry["source"]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ConfigError(f"{field}.value", f"must be a finite number, got {value!r}")
    if not lo <= value <= hi:
        raise ConfigError(f"{field}.value", f"{value:g} is outside [{lo:g}, {hi:g}]")
    if not isinstance(source, str) or not source.strip():
        raise ConfigError(f"{field}.source", "must be a non-empty text naming where the value was published")
    return float(value)
