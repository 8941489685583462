"""Vehicle categories V1, V2, V3 (paper: PC-SI, PC-CI, tractor-semitrailer), the fleet of an env and the traffic mix.

All parameters are SI with the unit in the name. Every value carries the public source it was
taken from. IDM parameters are *bumper-to-bumper* in the literature; highway-env measures gaps
centre to centre, so :mod:`envs.bounded_vehicle` adds half of both vehicle lengths.

A :class:`Fleet` is the categories one env config can name: the shipped V1-V3 (:data:`SHIPPED_FLEET`)
and the vehicles of config ``categories`` (:mod:`envs.user_categories`). The config keys ``ego_category``
(:func:`parse_ego_choice`) and ``traffic_mix`` (:func:`parse_traffic_mix`; also a preset of published
traffic statistics by name, :mod:`dynamics.traffic_mix`) are parsed against it, the same in every env.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from envs.checks import interval, key_text, known_keys, nearest_key, real, show

#: standard gravity [m/s²] (CGPM 1901, exact by definition)
G_MPS2 = 9.80665


@dataclass(frozen=True)
class IDMParams:
    """Intelligent Driver Model parameters (Treiber, Hennecke, Helbing 2000, Phys. Rev. E 62, 1805)."""

    jam_gap_m: float  #: s0, bumper-to-bumper gap at standstill [m]
    time_headway_s: float  #: T, desired time headway [s]
    comfort_acc_mps2: float  #: a, desired (comfortable) acceleration [m/s²]
    comfort_decel_mps2: float  #: b, comfortable deceleration, positive [m/s²]


@dataclass(frozen=True)
class VehicleCategory:
    """One vehicle category: collision size, IDM behaviour, load range and brake capability."""

    name: str
    description: str
    length_m: float
    width_m: float
    max_load_kg: float  #: largest additional load (payload) accepted [kg]
    idm: IDMParams
    #: brake-system capability on a high-friction surface, as deceleration on the flat [m/s²];
    #: the applied bound is min(this, mu * g * cos(alpha)) + g * sin(alpha), see :mod:`envs.bounds`.
    brake_decel_mps2: float
    limits_key: str  #: key of its coefficient file in :class:`envs.accel_limits.LimitsRegistry`
    #: a user category (config ``categories``): the shipped category it is built on, whose IDM parameters it
    #: drives with and whose one-hot, colour and truck speed factor it takes; "" for a shipped category
    base: str = ""

    @property
    def base_name(self) -> str:
        """The shipped category this one observes, renders and drives as: its ``base``, else its own name."""
        return self.base or self.name


CATEGORIES: dict[str, VehicleCategory] = {
    "V1": VehicleCategory(
        name="V1",
        description="passenger car, SI engine, 5-speed gearbox (paper: PC-SI)",
        # the V1 preset behind the fitted limits (configs/vehicles/v1_pc_si.yaml, cars-data record via
        # JRCSTU/co2mpas_driver row 40516): 4.027 m x 1.707 m, payload 1580 − 1065 − 75 = 440 kg
        length_m=4.027,
        width_m=1.707,
        max_load_kg=440.0,
        idm=IDMParams(
            jam_gap_m=2.0,  # s0 = 2 m: MovSim-JS idmParameters.js (docs/parameter_sources.md sec. 12)
            time_headway_s=1.5,  # T = 1.5 s: MovSim-JS car; = highway-env 1.12.1 IDMVehicle.TIME_WANTED
            comfort_acc_mps2=3.0,  # a = 3 m/s²: highway-env 1.12.1 IDMVehicle.COMFORT_ACC_MAX (comparability)
            comfort_decel_mps2=5.0,  # b = 5 m/s²: highway-env 1.12.1 -IDMVehicle.COMFORT_ACC_MIN
        ),
        # engineering choice, μ-limited with ABS on dry asphalt: docs/parameter_sources.md sec. 12
        # ("adopted 8-9 m/s², UNSOURCED"); UN R13-H minimum for M1 is 6.43 m/s² (not verified)
        brake_decel_mps2=8.0,
        limits_key="V1",
    ),
    "V2": VehicleCategory(
        name="V2",
        description="passenger car, CI engine, 5-speed gearbox (paper: PC-CI)",
        # the V2 preset behind the fitted limits (configs/vehicles/v2_pc_ci.yaml, JRC row 39393):
        # 3.546 m x 1.627 m, payload 1420 − 955 − 75 = 390 kg
        length_m=3.546,
        width_m=1.627,
        max_load_kg=390.0,
        idm=IDMParams(
            jam_gap_m=2.0,  # as V1 (MovSim-JS)
            time_headway_s=1.5,  # as V1 (MovSim-JS, highway-env)
            comfort_acc_mps2=3.0,  # as V1 (highway-env)
            comfort_decel_mps2=5.0,  # as V1 (highway-env)
        ),
        brake_decel_mps2=8.0,  # as V1
        limits_key="V2",
    ),
    "V3": VehicleCategory(
        name="V3",
        description="tractor with semitrailer (paper: heavy duty car with semitrailer)",
        # 96/53/EC Annex I 1.1/1.2: <= 16.50 m, <= 2.55 m; CommonRoad parameters_vehicle4.py l_total = 16.5
        length_m=16.5,
        width_m=2.55,
        # payload of the V3 preset behind the fitted limits (configs/vehicles/v3_tractor_semitrailer.yaml):
        # 40 000 kg gross combination mass (VECTO Body_Trailers_Weights.csv; 96/53/EC) minus its tare
        max_load_kg=24925.0,
        idm=IDMParams(
            # MovSim-JS idmParameters.js truck values (docs/parameter_sources.md sec. 12):
            jam_gap_m=2.0,  # s0 = 2 m, as cars
            time_headway_s=1.8,  # T = 1.2 x car T = 1.8 s
            comfort_acc_mps2=0.96,  # a = 0.8 x 1.2 m/s²; a_max(v, grade, load) bounds it further
            comfort_decel_mps2=1.2,  # b = 1.2 m/s²
        ),
        # UN R13 service-brake minimum for category N (laden, type-0) 5.0 m/s² (docs/parameter_sources.md
        # sec. 12, "not verified"); the same section adopts 5-6 m/s² for a laden truck with EBS
        brake_decel_mps2=5.0,
        limits_key="V3",
    ),
}

#: dry asphalt peak friction coefficient: Magic Formula D = 1.0 for dry tarmac (MathWorks Simscape
#: "Tire-Road Interaction (Magic Formula)" typical values; docs/parameter_sources.md sec. 3)
DEFAULT_SURFACE_MU = 1.0

#: default traffic mix. Shares: illustrative, loosely after EU road freight share of vehicle-km
#: (heavy goods vehicles ~10 % of motorway traffic, e.g. DfT Road Traffic Statistics TRA0104);
#: V3 loads span empty to 24 t (semitrailer ST1 max gross mass 24 000 kg, VECTO
#: Body_Trailers_Weights.csv; inside the packaged V3 fit's load domain [0, 24 925] kg).
DEFAULT_TRAFFIC_MIX: dict[str, dict[str, Any]] = {
    "V1": {"share": 0.55, "load_kg": [0.0, 300.0]},
    "V2": {"share": 0.35, "load_kg": [0.0, 300.0]},
    "V3": {"share": 0.10, "load_kg": [0.0, 24000.0]},
}


def get_category(name: Any, field: str = "category",
                 categories: Mapping[str, VehicleCategory] | None = None) -> VehicleCategory:
    """The category called ``name`` among ``categories`` (default: the shipped :data:`CATEGORIES`); otherwise
    one ConfigError naming ``field``, the nearest defined name and every defined category."""
    known = CATEGORIES if categories is None else categories
    try:
        return known[name]
    except (KeyError, TypeError):
        near = nearest_key(name, known)
        hint = f"did you mean {near}? " if near is not None else ""
        user = "" if len(known) > len(CATEGORIES) else " (a vehicle of your own: config 'categories')"
        raise ConfigError(field, f"unknown vehicle category {show(name)}; {hint}defined: {list(known)}{user}") from None


#: the largest share of a category in a mix (shares are normalized; this keeps their sum finite)
MAX_SHARE = 1e6


@dataclass(frozen=True)
class LoadDistribution:
    """Per-vehicle additional load [kg]: fixed (low == high) or uniform on [low_kg, high_kg]."""

    low_kg: float
    high_kg: float

    def sample(self, rng: np.random.Generator) -> float:
        if self.low_kg == self.high_kg:
            return self.low_kg
        return float(rng.uniform(self.low_kg, self.high_kg))


@dataclass(frozen=True)
class CategoryChoice:
    """A weighted choice of categories, each with its load distribution (the traffic mix).

    ``categories``: the category of each name (default: the shipped category of that name)."""

    names: tuple[str, ...]
    probabilities: tuple[float, ...]
    loads: tuple[LoadDistribution, ...]
    categories: tuple[VehicleCategory, ...] = ()

    def __post_init__(self) -> None:
        if not self.categories:
            object.__setattr__(self, "categories", tuple(CATEGORIES[name] for name in self.names))

    def sample(self, rng: np.random.Generator) -> tuple[VehicleCategory, float]:
        """Draw (category, load_kg). A single-category choice draws no category random number."""
        i = 0 if len(self.names) == 1 else int(rng.choice(len(self.names), p=self.probabilities))
        return self.categories[i], self.loads[i].sample(rng)

    def drawable(self) -> Iterator[tuple[VehicleCategory, LoadDistribution]]:
        """(category, load distribution) of every category with a probability > 0, in order."""
        for cat, p, load in zip(self.categories, self.probabilities, self.loads, strict=True):
            if p > 0:
                yield cat, load


@dataclass(frozen=True)
class Fleet:
    """The categories one env config can name: the shipped :data:`CATEGORIES`, then the user's (config
    ``categories``, :func:`envs.user_categories.parse_categories`).

    ``traffic_loads``: per user category the ``load_kg`` of a bare share in ``traffic_mix`` (a number or [low,
    high] [kg], :meth:`traffic_load_kg`); ``limits_files``: per user category the absolute path of its
    coefficient file; ``vehicles``: per user category the vehicle its file must be fitted for (None: any)."""

    categories: Mapping[str, VehicleCategory]
    traffic_loads: Mapping[str, Any] = field(default_factory=dict)
    limits_files: Mapping[str, str] = field(default_factory=dict)
    vehicles: Mapping[str, str | None] = field(default_factory=dict)

    def traffic_load_kg(self, name: str) -> Any:
        """The ``load_kg`` of a bare share of category ``name`` in ``traffic_mix``: a user category's
        ``traffic_load_kg``, a shipped one's in :data:`DEFAULT_TRAFFIC_MIX` (read when asked), else 0 kg."""
        if name in self.traffic_loads:
            return self.traffic_loads[name]
        return DEFAULT_TRAFFIC_MIX.get(name, {}).get("load_kg", 0.0)

    def get(self, name: Any, field_name: str) -> VehicleCategory:
        """The category ``name`` (:func:`get_category`: ConfigError naming ``field_name`` and the defined ones)."""
        return get_category(name, field_name, self.categories)

    @property
    def user(self) -> tuple[str, ...]:
        """The names of the user's categories, in config order."""
        return tuple(self.limits_files)


def parse_load(field: str, value: Any, category: VehicleCategory) -> LoadDistribution:
    """``load_kg`` as a number (fixed) or ``[low, high]`` (uniform). Checks the category limit."""
    low, high = interval(field, value, 0.0, math.inf, "kg", scalar=True)
    if high > category.max_load_kg:
        raise ConfigError(
            field, f"{high:g} kg is above the {category.name} limit of {category.max_load_kg:g} kg"
        )
    return LoadDistribution(low, high)


#: the load of ``ego_load_kg: "random"``: uniform over [0, the category's limit]
RANDOM_LOAD = "random"


def parse_ego_choice(category_spec: Any, load_spec: Any,
                     fitted_high_kg: Callable[[VehicleCategory], float] | None = None,
                     fleet: Fleet | None = None) -> CategoryChoice:
    """Config ``ego_category`` with ``ego_load_kg``, the same keys in every env.

    ``ego_category``: a category name of ``fleet`` (default :data:`SHIPPED_FLEET`; ``"V3"``, or a user
    category) or ``{"V1": p, "V3": q}`` (drawn per episode; probabilities normalized). ``ego_load_kg``: a number
    [kg] (fixed), ``[low, high]`` (uniform per episode), or ``"random"``: uniform over [0, the category's
    ``max_load_kg``], capped at ``fitted_high_kg(category)`` [kg] (the top of its coefficient file's load domain;
    None: no cap) for every category with probability > 0. A fixed or uniform load is checked against each
    category's limit (ConfigError naming ``ego_load_kg``)."""
    fleet = SHIPPED_FLEET if fleet is None else fleet
    if isinstance(category_spec, str):
        shares = {fleet.get(category_spec, "ego_category").name: 1.0}
    elif isinstance(category_spec, Mapping) and category_spec:
        shares = {fleet.get(k, f"ego_category.{key_text(k)}").name:
                  real(f"ego_category.{key_text(k)}", v, 0.0, MAX_SHARE) for k, v in category_spec.items()}
    else:
        raise ConfigError("ego_category", f"must be a category name ({', '.join(fleet.categories)}) or "
                                          f"{{'V1': p, ...}}, got {show(category_spec)}")
    if isinstance(load_spec, str) and load_spec != RANDOM_LOAD:
        raise ConfigError("ego_load_kg", f"must be a number, [low, high] or {RANDOM_LOAD!r} [kg], "
                                         f"got {show(load_spec)}")
    random_load = isinstance(load_spec, str)  # RANDOM_LOAD, the only string accepted
    loads, cats = [], []
    for name, p in shares.items():
        cat = fleet.categories[name]
        cats.append(cat)
        if random_load:
            high = cat.max_load_kg
            if fitted_high_kg is not None and p > 0:
                high = min(high, fitted_high_kg(cat))
            loads.append(LoadDistribution(0.0, high))
        else:
            loads.append(parse_load("ego_load_kg", load_spec, cat))
    total = sum(shares.values())
    if total <= 0:
        raise ConfigError("ego_category", "the probabilities sum to zero")
    return CategoryChoice(tuple(shares), tuple(p / total for p in shares.values()), tuple(loads), tuple(cats))


#: the key of the ``traffic_mix`` mapping that names a preset (``{"preset": name, "as": {...}}``); no category
#: may be called so (:mod:`envs.user_categories`)
PRESET_KEY = "preset"
#: the keys of the preset form of ``traffic_mix``
PRESET_FORM_KEYS = (PRESET_KEY, "as")


def parse_traffic_mix(spec: Any, fleet: Fleet | None = None) -> CategoryChoice:
    """Config ``traffic_mix``, the same key in every env, over the categories of ``fleet`` (default
    :data:`SHIPPED_FLEET`):

    * ``{"V1": 0.55, "V3": 0.1}``: bare shares, each category with its default loads
      (:meth:`Fleet.traffic_load_kg`: :data:`DEFAULT_TRAFFIC_MIX` for V1-V3, a user category's ``traffic_load_kg``), or
      ``{"V3": {"share": 0.1, "load_kg": [0, 24000]}}`` (a missing share is 0, a missing load 0 kg); the forms
      mix freely. Shares are normalized.
    * ``"norway_all_roads"``: a preset of published traffic statistics (:mod:`dynamics.traffic_mix`), each of
      its categories the env category of the same name with its default loads. A preset category with a share
      > 0 that ``fleet`` does not define (N1 vans, N3 rigid lorries, M3 buses: the project ships V1-V3 only) is
      refused, naming its share: define it in config ``categories``, or map it explicitly:
    * ``{"preset": "norway_all_roads", "as": {"N1": "MYVAN", "N3": "V3", "M3": None}}``: the preset with each
      listed preset category counted as the env category given (shares of several add up), or left out (None;
      the other shares renormalized)."""
    fleet = SHIPPED_FLEET if fleet is None else fleet
    if isinstance(spec, str):
        spec = _preset_shares(spec, {}, fleet, "traffic_mix")
    elif isinstance(spec, Mapping) and PRESET_KEY in spec:
        spec = known_keys("traffic_mix", spec, PRESET_FORM_KEYS)
        mapped = spec.get("as", {})
        if not isinstance(mapped, Mapping):
            raise ConfigError("traffic_mix.as", f"must be a mapping of preset category to env category or None, "
                                                f"got {show(mapped)}")
        spec = _preset_shares(spec[PRESET_KEY], mapped, fleet, f"traffic_mix.{PRESET_KEY}")
    if not isinstance(spec, Mapping) or not spec:
        raise ConfigError("traffic_mix", f"must be a preset name or a non-empty mapping keyed by category, "
                                         f"got {show(spec)}")
    names, shares, loads, cats = [], [], [], []
    for name, entry in spec.items():
        field_name = f"traffic_mix.{key_text(name)}"
        cat = fleet.get(name, field_name)
        if not isinstance(entry, Mapping):
            entry = {"share": entry, "load_kg": fleet.traffic_load_kg(cat.name)}
        entry = known_keys(field_name, entry, ("share", "load_kg"))
        names.append(cat.name)
        cats.append(cat)
        shares.append(real(f"{field_name}.share", entry.get("share", 0.0), 0.0, MAX_SHARE))
        loads.append(parse_load(f"{field_name}.load_kg", entry.get("load_kg", 0.0), cat))
    total = sum(shares)
    if total <= 0:
        raise ConfigError("traffic_mix", "the shares sum to zero")
    return CategoryChoice(tuple(names), tuple(s / total for s in shares), tuple(loads), tuple(cats))


def _preset_shares(name: Any, mapped: Mapping[Any, Any], fleet: Fleet, field_name: str) -> dict[str, float]:
    """The bare shares of preset ``name`` over ``fleet``'s categories, its categories renamed or dropped by
    ``mapped`` (preset category -> env category name, or None); ConfigError naming ``field_name`` for an unknown
    preset or a preset share > 0 no category of ``fleet`` takes, naming ``traffic_mix.as.*`` for a mapping of a
    category the presets do not have or to a category ``fleet`` does not define."""
    from dynamics.traffic_mix import CATEGORIES as PRESET_CATEGORIES
    from dynamics.traffic_mix import load_traffic_mix_presets

    presets = load_traffic_mix_presets()
    if not isinstance(name, str) or name not in presets:
        near = nearest_key(name, presets)
        hint = f"did you mean {near}? " if near is not None else ""
        raise ConfigError(field_name, f"unknown traffic-mix preset {show(name)}; {hint}presets: {sorted(presets)} "
                                      "(dynamics/data/traffic_mix.yaml)")
    for key, target in mapped.items():
        where = f"traffic_mix.as.{key_text(key)}"
        if key not in PRESET_CATEGORIES:
            raise ConfigError(where, f"is not a category of the presets; they have {list(PRESET_CATEGORIES)}")
        if target is not None:
            fleet.get(target, where)
    shares: dict[str, float] = {}
    missing: dict[str, float] = {}
    for cat, share in presets[name].items():
        target = mapped.get(cat, cat)
        if share <= 0.0 or target is None:
            continue
        if target not in fleet.categories:
            missing[cat] = share
            continue
        shares[target] = shares.get(target, 0.0) + share
    if missing:
        gives = ", ".join(f"{cat} {100.0 * share:.1f} %" for cat, share in missing.items())
        left_out = ", ".join(f"{cat!r}: None" for cat in missing)
        raise ConfigError(field_name, f"preset {name!r} gives {gives} of its traffic to categories this env does "
                                      f"not define (defined: {', '.join(fleet.categories)}); define them in config "
                                      "'categories' (a coefficient file from maxaccel limits), or say what they "
                                      f"count as: {{'preset': {name!r}, 'as': {{{left_out}}}}} (None: left out, "
                                      "the other shares renormalized; or a defined category)")
    if not shares:
        raise ConfigError("traffic_mix.as", f"leaves out every category of preset {name!r}: no traffic to draw")
    return shares


#: the fleet of an env config without ``categories``: V1, V2 and V3
SHIPPED_FLEET = Fleet(CATEGORIES)
