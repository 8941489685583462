"""Config ``categories``: vehicles of your own as env categories, the same key and schema in every maxaccel env.

A user category is a coefficient file of your vehicle (``maxaccel limits --vehicle my_van.yaml --out
my_van_limits.json``, :mod:`dynamics.commands.limits`) with the sizes the env needs and the shipped category
it is built on::

    "categories": {
        "MYVAN": {
            "limits_file": "my_van_limits.json",   # required: filed under category MYVAN
            "length_m": 6.84, "width_m": 2.0,      # required: collision footprint [m]
            "payload_kg": 1325,                    # required: largest load [kg], within the file's load domain
            "base_category": "V2",                 # required: V1 | V2 | V3 (below)
            "brake_decel_mps2": 7.0,               # optional: brake capability [m/s²], default the base's
            "traffic_load_kg": [0, 600],           # optional: load of a bare share in traffic_mix, default 0 kg
            "vehicle": "my_van",                   # optional: the file must be fitted for this vehicle
            "description": "my delivery van",      # optional
        }
    }

Then ``"ego_category": "MYVAN"`` and ``"traffic_mix": {"V1": 0.6, "MYVAN": 0.4}`` (also a preset, with
``"as": {"N1": "MYVAN"}``, :func:`envs.categories.parse_traffic_mix`) take it like V1-V3, under every
``acceleration_model`` the file carries (``maxaccel limits`` writes all three).

**The base category** gives what the coefficient file does not: the IDM parameters the vehicle drives with in
traffic, the brake capability (unless ``brake_decel_mps2``), the truck speed factor of priority traffic (V3),
the render colour and, in the departure envs, the ``category`` one-hot of the observation. So a policy trained
on V1-V3 runs a user vehicle with the observation space unchanged; it sees the vehicle as its base class
(and its load as a fraction of ``payload_kg``), while the vehicle accelerates as its own file says.

Every check is one ConfigError naming the field (:func:`parse_categories`): an unknown key (the nearest known
one suggested), a missing or non-existent ``limits_file``, a name that is not 1-32 letters, digits, - and _
or that is a shipped category (V1, V2, V3, V3-loaded, V3-unloaded, in any case) or ``preset``, sizes, payload
and brake capability outside the ranges below. The file itself is checked when the env's limits registry
loads it (:class:`envs.accel_limits.LimitsRegistry`): filed under this category, of the model's basis,
``payload_kg`` within its load domain, fitted for ``vehicle`` if given.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError
from dynamics.limits import PACKAGED_FILES
from envs.accel_limits import _existing_file
from envs.categories import CATEGORIES, PRESET_KEY, SHIPPED_FLEET, Fleet, VehicleCategory, parse_load
from envs.checks import choice, key_text, known_keys, real, show

#: the keys of one user category, required first
REQUIRED_KEYS = ("limits_file", "length_m", "width_m", "payload_kg", "base_category")
OPTIONAL_KEYS = ("brake_decel_mps2", "traffic_load_kg", "vehicle", "description")
USER_CATEGORY_KEYS = REQUIRED_KEYS + OPTIONAL_KEYS
#: a category name: what a coefficient file can be filed under (dynamics.limits, maxaccel limits --category)
NAME_PATTERN = re.compile(r"[A-Za-z0-9_-]{1,32}")
#: names no user category may take: the packaged coefficient files' categories (any case) and the key of
#: the preset form of ``traffic_mix``
RESERVED_NAMES = tuple(sorted({key.split(":")[0] for key in PACKAGED_FILES})) + (PRESET_KEY,)
#: accepted ``length_m`` [m]: engineering bound, from 1.5 m (shorter than any road car) to 16.5 m, the longest
#: vehicle the scenes are laid out for: the articulated vehicle of Council Directive 96/53/EC Annex I 1.1 (V3,
#: envs.categories; the departure scene's set-back stop lines and all-red time, envs.departure.road)
LENGTH_RANGE_M = (1.5, 16.5)
#: accepted ``width_m`` [m]: engineering bound, 1.0 m up to the 2.60 m of a conditioned body (96/53/EC Annex I
#: 1.2; 2.55 m otherwise), which fits the 3.5 m lanes of every scene
WIDTH_RANGE_M = (1.0, 2.6)
#: accepted ``payload_kg`` [kg]: engineering bound, above 0 (the observation divides the load by it) up to 44 t,
#: the largest authorised weight of a vehicle combination in 96/53/EC Annex I (combined transport; not verified
#: here), which every payload stays below
PAYLOAD_RANGE_KG = (1.0, 44000.0)
#: accepted ``brake_decel_mps2`` [m/s²]: engineering bound, 1 m/s² up to the shipped cars' 8 m/s²
#: (envs.categories): the departure reward's crash-worse-than-success bound assumes no vehicle brakes harder
#: (envs.departure.config.RewardWeights.crash_margin)
BRAKE_RANGE_MPS2 = (1.0, 8.0)


def parse_categories(spec: Any) -> Fleet:
    """Config ``categories`` (module doc): the shipped fleet plus each user category, in config order.
    ``{}`` or None: :data:`envs.categories.SHIPPED_FLEET`. ConfigError naming the first bad field."""
    if spec is None or (isinstance(spec, Mapping) and not spec):
        return SHIPPED_FLEET
    if not isinstance(spec, Mapping):
        raise ConfigError("categories", f"must be a mapping of category name to its keys "
                                        f"({', '.join(REQUIRED_KEYS)}, ...), got {show(spec)}")
    cats: dict[str, VehicleCategory] = dict(CATEGORIES)
    loads: dict[str, Any] = {}
    files: dict[str, str] = {}
    vehicles: dict[str, str | None] = {}
    for name, entry in spec.items():
        field = f"categories.{key_text(name)}"
        _check_name(name, field)
        cat, load, path, vehicle = _user_category(name, entry, field)
        cats[name], loads[name], files[name], vehicles[name] = cat, load, path, vehicle
    return Fleet(cats, loads, files, vehicles)


def _check_name(name: Any, field: str) -> None:
    """A user category's name: a file's category name, none of :data:`RESERVED_NAMES` in any case."""
    if not isinstance(name, str) or not NAME_PATTERN.fullmatch(name):
        raise ConfigError(field, "a category name must be 1-32 letters, digits, - and _")
    for reserved in RESERVED_NAMES:
        if name.upper() != reserved.upper():
            continue
        if reserved == PRESET_KEY:
            raise ConfigError(field, f"{name!r} is reserved: the key of the preset form of traffic_mix; name your "
                                     "vehicle otherwise")
        shipped = ", ".join(r for r in RESERVED_NAMES if r != PRESET_KEY)
        raise ConfigError(field, f"{name!r} is a shipped category ({shipped}); name your vehicle otherwise (and "
                                 "its file: maxaccel limits --category)")


def _user_category(name: str, entry: Any, field: str) -> tuple[VehicleCategory, Any, str, str | None]:
    """(category, load of a bare traffic share, absolute path of the file, vehicle or None) of one entry."""
    if not isinstance(entry, Mapping):
        raise ConfigError(field, f"must be a mapping with {', '.join(REQUIRED_KEYS)}, got {show(entry)}")
    entry = known_keys(field, entry, USER_CATEGORY_KEYS)
    for key in REQUIRED_KEYS:
        if key not in entry:
            raise ConfigError(f"{field}.{key}", f"missing ({name} needs {', '.join(REQUIRED_KEYS)})")
    path = _existing_file(f"{field}.limits_file", entry["limits_file"])
    base = CATEGORIES[choice(f"{field}.base_category", entry["base_category"], tuple(CATEGORIES))]
    description = entry.get("description", f"user category {name} on {base.name}")
    if not isinstance(description, str):
        raise ConfigError(f"{field}.description", f"must be a text, got {show(description)}")
    vehicle = entry.get("vehicle")
    if vehicle is not None and not isinstance(vehicle, str):
        raise ConfigError(f"{field}.vehicle", f"must be the name of the vehicle the file was fitted for, "
                                              f"got {show(vehicle)}")
    cat = VehicleCategory(
        name=name,
        description=description,
        length_m=real(f"{field}.length_m", entry["length_m"], *LENGTH_RANGE_M, "m"),
        width_m=real(f"{field}.width_m", entry["width_m"], *WIDTH_RANGE_M, "m"),
        max_load_kg=real(f"{field}.payload_kg", entry["payload_kg"], *PAYLOAD_RANGE_KG, "kg"),
        idm=base.idm,
        brake_decel_mps2=real(f"{field}.brake_decel_mps2", entry.get("brake_decel_mps2", base.brake_decel_mps2),
                              *BRAKE_RANGE_MPS2, "m/s²"),
        limits_key=name,
        base=base.name,
    )
    load = entry.get("traffic_load_kg", 0.0)
    parse_load(f"{field}.traffic_load_kg", load, cat)
    return cat, load, path, vehicle


__all__ = ["BRAKE_RANGE_MPS2", "LENGTH_RANGE_M", "OPTIONAL_KEYS", "PAYLOAD_RANGE_KG", "REQUIRED_KEYS",
           "RESERVED_NAMES", "USER_CATEGORY_KEYS", "WIDTH_RANGE_M", "parse_categories"]
