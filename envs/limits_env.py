"""Environment mixin shared by the maxaccel envs of the highway-env family: config keys, mode switch, grade,
setter, info, rendering.

It is mixed *in front of* a highway-env env class (``class X(MaxAccelEnvMixin, IntersectionEnv)``)
and only overrides methods; highway-env's classes are never modified.

Config keys added (see docs/envs.md; the first ten have the same names and value forms in every maxaccel env):

``acceleration_limits``  ``"realistic"`` (default) or ``"stock"`` (highway-env exactly): the ego's limits
``traffic_acceleration_limits``  ``"same"`` (default: as ``acceleration_limits``), ``"stock"`` or
                         ``"realistic"``: the traffic's limits, apart from the ego's
``acceleration_model``   the limits model of the realistic bound: ``"envelope"`` (default,
                         :data:`envs.accel_limits.DEFAULT_MODEL`), ``"gear_spline"`` or ``"eq3"``
                         (:data:`dynamics.limits.MODELS`, :class:`envs.accel_limits.LimitsRegistry`)
``limits_files``         ``{"V1": path, ...}`` overrides the packaged coefficient files
``categories``           vehicles of your own: ``{"MYVAN": {"limits_file": path, "length_m": ..., ...}}``
                         (:mod:`envs.user_categories`), then usable in ``ego_category`` and ``traffic_mix``
``ego_category``         ``"V1"`` or ``{"V1": p, "V3": q}`` (drawn per episode)
``ego_load_kg``          a number [kg], ``[low, high]`` (uniform per episode) or ``"random"``
``traffic_mix``          ``{"V1": .55, ...}`` (default loads), ``{"V3": {"share": .1, "load_kg": [0, 24000]}, ...}``
                         or a preset of published traffic statistics (``"norway_all_roads"``,
                         :func:`envs.categories.parse_traffic_mix`)
``grade_pct``            a number [%] or ``[low, high]`` (uniform per episode)
``surface_mu``           peak tyre-road friction coefficient [-]
``grade_lanes``, ``grade_uphill_heading_deg``, ``grade_profiles``  where the grade lies (this family only;
                         :class:`envs.grade.GradeSpec`)

The traffic's braking bound per ``traffic_acceleration_limits`` mode: stock, highway-env's own (its
IDM traffic clipped at +-6 m/s², highway-env 1.12.1 ``IDMVehicle.ACC_MAX``); realistic,
-(min(b_brake, μ g cos α) + g sin α), b_brake the category's ``brake_decel_mps2``
(:mod:`envs.categories`: cars 8 m/s², V3 5 m/s²). A grade is drawn when either mode is realistic,
and the ego's category sample too, so the traffic's random draws do not depend on the ego's mode.

The whole config is checked before highway-env sees any of it: highway-env's own keys through the env's
:attr:`MaxAccelEnvMixin.CONFIG_SCHEMA` (:mod:`envs.highway_config`), these keys here, ``other_vehicles_type``
against the env's allow-list (:attr:`MaxAccelEnvMixin.TRAFFIC_CLASSES`); an unknown key is refused with the
nearest valid one suggested. As in highway-env, ``configure(cfg)``, ``config.update(cfg)`` and
``reset(options={"config": cfg})`` take effect at the next ``reset()``: ``configure`` and :meth:`set_conditions`
check at once (ConfigError, nothing changed), a direct ``config.update`` is checked at that reset.
``step`` checks the action (:mod:`envs.action_check`) before anything moves.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import numpy as np

from dynamics.errors import ConfigError
from envs.accel_limits import DEFAULT_MODEL, LimitsRegistry, check_model
from envs.action_check import check_action
from envs.actions import bounded_action_factory
from envs.bounded_vehicle import BOUNDED_TRAFFIC, EGO_COLOUR, BoundedVehicleMixin
from envs.bounds import FittedUse, VehicleBound, check_fitted_domains, check_mode, check_surface_mu, traffic_mode
from envs.categories import (
    DEFAULT_SURFACE_MU,
    CategoryChoice,
    VehicleCategory,
    parse_ego_choice,
    parse_traffic_mix,
)
from envs.checks import show
from envs.grade import GRADE_KEYS, GradeSpec, draw_grade_overlay
from envs.highway_config import HighwayConfigSchema
from envs.highway_render import draw_legend
from envs.user_categories import parse_categories

#: the part of every highway-env family env's spec sheet (class docstring) that the mixin defines,
#: appended by :func:`with_limits_spec`
LIMITS_SPEC = """
    ``traffic_acceleration_limits``: ``"same"`` (default: as ``acceleration_limits``), ``"stock"`` or
    ``"realistic"``: the traffic's limits apart from the ego's; braking bounds: :mod:`envs.limits_env`.

    ``acceleration_model`` (realistic mode): ``"envelope"`` (default; the best audit figures, docs/validation.md),
    ``"gear_spline"`` or ``"eq3"`` (to reproduce the paper); the models: :mod:`envs.accel_limits`.

    **Changing the config**: ``set_conditions(**keys)`` (also ``vec_env.env_method("set_conditions", ...)``),
    ``configure(cfg)``, ``config.update(cfg)`` or ``reset(options={"config": cfg})``, effective at the next
    ``reset()``; an unknown key is refused with the nearest valid one suggested.

    **Rendering**: ``render_mode="human"`` or ``"rgb_array"`` (also under ``SDL_VIDEODRIVER=dummy``, and through
    ``gymnasium.wrappers.RecordVideo``): highway-env's renderer, realistic vehicles coloured by category (V1
    blue, V2 violet, V3 orange, ego green, crashed red), graded lanes tinted, a legend.

    **Info**: highway-env's keys plus ``acceleration_limits``, ``traffic_acceleration_limits`` (resolved),
    ``acceleration_model``, ``surface_mu``, ``raw_command_mps2``, ``applied_acceleration_mps2``,
    ``a_max_mps2``, ``grade_pct``, ``ego_category``, ``ego_load_kg``.
"""


def with_limits_spec(cls: type) -> type:
    """Class decorator: put :data:`LIMITS_SPEC` into the env's spec sheet, before its version history."""
    head, marker, tail = (cls.__doc__ or "").partition("    **Version history**")
    cls.__doc__ = head.rstrip() + "\n" + LIMITS_SPEC + ("\n" + marker + tail if marker else "")
    return cls


#: the maxaccel config keys of the highway-env family (parsed by :class:`_Parsed` and the traffic check)
MAXACCEL_KEYS = ("acceleration_limits", "traffic_acceleration_limits", "acceleration_model", "limits_files",
                 "categories", "ego_category", "ego_load_kg", "traffic_mix", *GRADE_KEYS, "surface_mu",
                 "other_vehicles_type")
#: keys of an earlier schema, refused with the keys that replaced them
REPLACED_KEYS = {
    "ego": "replaced by ego_category and ego_load_kg, the keys of every maxaccel env (docs/envs.md)",
    "grade": "replaced by grade_pct (a number or [low, high]) and grade_lanes, grade_uphill_heading_deg, "
             "grade_profiles (docs/envs.md)",
}
#: config keys that change the observation or action space: not accepted by ``set_conditions``
SPACE_KEYS = ("observation", "action")


def _same(a: Any, b: Any) -> bool:
    """``a == b`` for config values, False where equality is not a truth value (arrays)."""
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


class _Parsed:
    """Validated view of the maxaccel config keys."""

    def __init__(self, config: Mapping[str, Any], registry: LimitsRegistry | None) -> None:
        self.mode = check_mode(config["acceleration_limits"])  #: the ego's limits
        #: the traffic's limits, ``traffic_acceleration_limits`` resolved: "stock" | "realistic"
        self.traffic_mode = traffic_mode(config["traffic_acceleration_limits"], self.mode)
        self.model = check_model(config["acceleration_model"])
        self.surface_mu = check_surface_mu(config["surface_mu"])
        #: the ``limits_files`` and ``categories`` the registry was made from
        self.limits_files: Any = copy.deepcopy(config["limits_files"])
        self.categories: Any = copy.deepcopy(config["categories"])
        self.registry = registry if registry is not None else LimitsRegistry(
            config["limits_files"], self.model, parse_categories(config["categories"]))
        fleet = self.registry.fleet
        self.ego: CategoryChoice = parse_ego_choice(config["ego_category"], config["ego_load_kg"],
                                                    self._fitted_load_high_kg if self.mode == "realistic" else None,
                                                    fleet)
        self.mix: CategoryChoice = parse_traffic_mix(config["traffic_mix"], fleet)
        self.grade: GradeSpec = GradeSpec.from_config(config)
        if self.any_realistic:
            self._check_domains()

    def reuses(self, config: Mapping[str, Any]) -> bool:
        """Whether ``config`` names the coefficient files, the user categories and the model of this registry."""
        return (_same(config["limits_files"], self.limits_files) and _same(config["categories"], self.categories)
                and _same(config["acceleration_model"], self.model))

    def _fitted_load_high_kg(self, category: VehicleCategory) -> float:
        """The top of ``category``'s fitted load domain [kg] (``ego_load_kg: "random"`` in realistic mode)."""
        return float(self.registry.limits(category.limits_key).domain("load_kg")[1])

    @property
    def any_realistic(self) -> bool:
        """The ego or the traffic has realistic limits: the episode draws a grade and its ego sample."""
        return "realistic" in (self.mode, self.traffic_mode)

    def _check_domains(self) -> None:
        """Loads and grades of every category with realistic limits the ego or the traffic can draw, in the
        fitted domain."""
        grades = self.grade.extent_pct()
        uses = []
        if self.mode == "realistic":
            uses += [FittedUse("ego_load_kg", cat, load, grades) for cat, load in self.ego.drawable()]
        if self.traffic_mode == "realistic":
            uses += [FittedUse(f"traffic_mix.{cat.name}.load_kg", cat, load, grades)
                     for cat, load in self.mix.drawable()]
        check_fitted_domains(self.registry, uses, "grade_pct", self.surface_mu)


class MaxAccelEnvMixin:
    """Realistic acceleration limits and grade for a highway-env env. See module docstring."""

    #: highway-env traffic class path -> our bounded class path for this env
    TRAFFIC_CLASSES: dict[str, str] = BOUNDED_TRAFFIC
    DEFAULT_TRAFFIC_CLASS = "envs.bounded_vehicle.BoundedIDMVehicle"
    #: highway-env's config keys of this env and their checks
    CONFIG_SCHEMA: HighwayConfigSchema
    #: default of ``grade_uphill_heading_deg`` (None: every lane climbs in its own direction of travel)
    DEFAULT_UPHILL_HEADING_DEG: float | None = None

    config: dict[str, Any]
    road: Any
    controlled_vehicles: list[Any]
    np_random: np.random.Generator
    viewer: Any
    render_mode: str | None
    enable_auto_render: bool
    _mx: _Parsed  #: the settings of the running episode (set at reset)
    #: the config last checked (a copy) and its settings: the next episode's while ``config`` equals the copy
    _mx_next: tuple[dict[str, Any], _Parsed] | None = None
    _mx_rng: np.random.Generator | None = None
    _mx_episode_grade_pct: float = 0.0

    @classmethod
    def default_config(cls) -> dict[str, Any]:
        config: dict[str, Any] = super().default_config()  # type: ignore[misc]
        config.update(
            {
                "acceleration_limits": "realistic",
                "traffic_acceleration_limits": "same",
                "acceleration_model": DEFAULT_MODEL,
                "limits_files": {},
                "categories": {},
                "ego_category": "V1",
                "ego_load_kg": 0.0,
                # the shares of envs.categories.DEFAULT_TRAFFIC_MIX, each with its default loads
                "traffic_mix": {"V1": 0.55, "V2": 0.35, "V3": 0.10},
                "grade_pct": 0.0,
                "grade_lanes": "all",
                "grade_uphill_heading_deg": cls.DEFAULT_UPHILL_HEADING_DEG,
                "grade_profiles": {},
                "surface_mu": DEFAULT_SURFACE_MU,
                "other_vehicles_type": cls.DEFAULT_TRAFFIC_CLASS,
            }
        )
        return config

    # ---------------------------------------------------------------- configuration
    def configure(self, config: Mapping[str, Any] | None) -> None:
        """Check ``config`` in full (ConfigError, nothing changed), then apply it: effective at the next reset."""
        update = {} if config is None else config
        if not isinstance(update, Mapping):
            raise ConfigError("config", f"must be a mapping of config keys, got {show(update)}")
        reload = bool({"limits_files", "categories", "acceleration_model"} & set(update))
        parsed, traffic = self._check({**self.config, **update}, reload)
        super().configure(dict(update))  # type: ignore[misc]
        self.config["other_vehicles_type"] = traffic
        self._mx_next = (copy.deepcopy(self.config), parsed)

    def _check(self, candidate: dict[str, Any], reload: bool) -> tuple[_Parsed, str]:
        """The settings of ``candidate`` and its traffic class path; ConfigError naming the first bad key.
        The coefficient files are read again if ``reload`` or if ``candidate`` names other files or model."""
        for key, replaced in REPLACED_KEYS.items():
            if key in candidate:
                raise ConfigError(key, replaced)
        self.CONFIG_SCHEMA.check(candidate, MAXACCEL_KEYS)
        traffic = self._traffic_class(candidate["other_vehicles_type"])
        previous = self._mx_next[1] if self._mx_next is not None else None
        keep = previous is not None and not reload and previous.reuses(candidate)
        parsed = _Parsed(candidate, previous.registry if keep and previous is not None else None)
        road = getattr(self, "road", None)
        if road is not None:
            parsed.grade.check_edges(road.network)
        return parsed, traffic

    def _next_settings(self) -> _Parsed:
        """The settings of the next episode: of ``config`` as it is now, checked again if it was changed in place
        (``config.update``) since it was last checked (ConfigError naming the key)."""
        if self._mx_next is None or not _same(self.config, self._mx_next[0]):
            parsed, traffic = self._check(dict(self.config), reload=False)
            self.config["other_vehicles_type"] = traffic
            if self.config["offscreen_rendering"] is None:  # as highway-env's configure
                self.config["offscreen_rendering"] = self.render_mode != "human"
            self._mx_next = (copy.deepcopy(self.config), parsed)
        return self._mx_next[1]

    def _traffic_class(self, value: Any) -> str:
        """Config ``other_vehicles_type``: a path on this env's allow-list (:attr:`TRAFFIC_CLASSES`, both
        sides) as the path of our bounded class. Nothing is imported by a name from the config."""
        allowed = {**{path: path for path in self.TRAFFIC_CLASSES.values()}, **self.TRAFFIC_CLASSES}
        if not isinstance(value, str) or value not in allowed:
            raise ConfigError("other_vehicles_type", f"{show(value)} is not one of {sorted(allowed)}")
        return allowed[value]

    def set_conditions(self, **kwargs: Any) -> None:
        """Update config entries (limits mode and model, ego category and load, grade, surface, traffic mix,
        highway-env's keys, ...) for the next reset: the setter of every maxaccel env.

        Validated at once (ConfigError, config unchanged). Keys that change the spaces (``observation``,
        ``action``) are refused. Usable as ``vec_env.env_method("set_conditions", acceleration_limits="stock",
        grade_pct=4.0)``.
        """
        for key in kwargs:
            if key in SPACE_KEYS:
                raise ConfigError(key, "changes the observation/action space; make a new env instead")
        self.configure(kwargs)

    @property
    def acceleration_limits(self) -> str:
        """The ego's mode of the next episode, ``"stock"`` or ``"realistic"``."""
        return self._next_settings().mode

    @property
    def traffic_acceleration_limits(self) -> str:
        """The traffic's mode of the next episode (``traffic_acceleration_limits`` resolved), ``"stock"`` or
        ``"realistic"``."""
        return self._next_settings().traffic_mode

    @property
    def acceleration_model(self) -> str:
        """The limits model of the next episode (:data:`dynamics.limits.MODELS`), e.g. ``"envelope"``."""
        return self._next_settings().model

    def step(self, action: Any) -> Any:
        """highway-env's step, once the action is known to lie in the action space (:mod:`envs.action_check`)."""
        check_action(self.action_space, action)
        return super().step(action)  # type: ignore[misc]

    def define_spaces(self) -> None:
        super().define_spaces()  # type: ignore[misc]
        self.action_type = bounded_action_factory(self, self.config["action"])
        self.action_space = self.action_type.space()

    # ---------------------------------------------------------------- episode set-up
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        """highway-env's reset, with the config as it is now: ``options={"config": cfg}`` is applied first
        (:meth:`configure`), a config changed in place is checked (ConfigError naming the key)."""
        if options and "config" in options:
            self.configure(options["config"])
            options = {k: v for k, v in options.items() if k != "config"}
        self._mx = self._next_settings()
        if seed is not None or self._mx_rng is None:
            # a separate stream: traffic spawning draws the same numbers in both modes
            self._mx_rng = np.random.default_rng(None if seed is None else [int(seed), 0x6D61])
        return super().reset(seed=seed, options=options)  # type: ignore[misc]

    @property
    def _rng(self) -> np.random.Generator:
        assert self._mx_rng is not None
        return self._mx_rng

    def _attach_grade(self) -> None:
        """Draw the episode's grade and attach the per-lane profiles to the road network (the ego or the
        traffic has realistic limits)."""
        if not self._mx.any_realistic:
            return
        g = self._mx.grade.draw(self._rng)
        self._mx_episode_grade_pct = g
        self.road.network.maxaccel_grade = self._mx.grade.build(self.road.network, g)

    def _make_bound(self, category: VehicleCategory, load_kg: float) -> VehicleBound:
        return VehicleBound.make(self._mx.registry, category, load_kg, self._mx.surface_mu)

    def _bind_traffic(self, vehicle: Any) -> None:
        """Give a traffic vehicle its category, load and bound (the traffic has realistic limits)."""
        if self._mx.traffic_mode == "realistic" and isinstance(vehicle, BoundedVehicleMixin):
            cat, load = self._mx.mix.sample(self._rng)
            vehicle.set_bound(self._make_bound(cat, load))

    def _bind_egos(self) -> None:
        """Give each ego its render colour and, with realistic limits, its category, load and bound, and the grade
        at its start. The ego's sample is drawn whenever the ego or the traffic has realistic limits, so the
        traffic's draws after it do not depend on the ego's mode."""
        for ego in self.controlled_vehicles:
            if isinstance(ego, BoundedVehicleMixin):
                ego.color = EGO_COLOUR
        if not self._mx.any_realistic:
            return
        for ego in self.controlled_vehicles:
            cat, load = self._mx.ego.sample(self._rng)
            if self._mx.mode == "realistic":
                ego.set_bound(self._make_bound(cat, load))
                ego.grade_pct = ego.grade_here_pct()

    # ---------------------------------------------------------------- outputs
    def _info(self, obs: Any, action: Any = None) -> dict[str, Any]:
        info: dict[str, Any] = super()._info(obs, action)  # type: ignore[misc]
        ego = self.controlled_vehicles[0] if self.controlled_vehicles else None
        info["acceleration_limits"] = self._mx.mode
        info["traffic_acceleration_limits"] = self._mx.traffic_mode
        info["acceleration_model"] = self._mx.model
        info["surface_mu"] = float(self._mx.surface_mu)
        if isinstance(ego, BoundedVehicleMixin):
            info["raw_command_mps2"] = float(ego.raw_command_mps2)
            info["applied_acceleration_mps2"] = float(ego.applied_acceleration_mps2)
            info["a_max_mps2"] = float(ego.a_max_mps2)
            info["grade_pct"] = float(ego.grade_pct)
            info["ego_category"] = ego.bound.category.name if ego.bound else "stock"
            info["ego_load_kg"] = float(ego.bound.load_kg) if ego.bound else 0.0
        return info

    def _make_viewer(self) -> Any:
        """highway-env's viewer (an env may place the window otherwise)."""
        from highway_env.envs.common.graphics import EnvViewer

        return EnvViewer(self)

    def render(self) -> Any:
        """highway-env's rendering plus the grade overlay (lane colour + annotation) and the category legend.

        An offscreen viewer (``rgb_array``) draws under ``SDL_VIDEODRIVER=dummy`` too: highway-env's viewer
        switches itself off under that driver (``EnvViewer.enabled``), which leaves every frame black."""
        if self.render_mode is None:
            return super().render()  # type: ignore[misc]
        if self.viewer is None:
            self.viewer = self._make_viewer()
            if self.viewer.offscreen:
                self.viewer.enabled = True
        self.enable_auto_render = True
        self.viewer.display()
        if self.viewer.enabled:
            self._draw_overlays(self.viewer.sim_surface)
        if not self.viewer.offscreen:
            if self.viewer.enabled:
                import pygame

                self.viewer.screen.blit(self.viewer.sim_surface, (0, 0))
                pygame.display.flip()
            self.viewer.handle_events()
        if self.render_mode == "rgb_array":
            return self.viewer.get_image()
        return None

    def _draw_overlays(self, surface: Any) -> None:
        """The grade overlay and the legend of categories, in the episode's modes."""
        if self._mx.any_realistic:
            draw_grade_overlay(surface, self.road)
        ego = self.controlled_vehicles[0] if self.controlled_vehicles else None
        bound = ego.bound if isinstance(ego, BoundedVehicleMixin) else None
        ego_text = "ego: stock" if bound is None else f"ego: {bound.category.name}, {bound.load_kg:.0f} kg"
        draw_legend(surface, ego_text, self._mx.traffic_mode == "realistic")
