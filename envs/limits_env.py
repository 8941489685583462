"""Environment mixin shared by all maxaccel envs: config keys, mode switch, grade, setter, info.

It is mixed *in front of* a highway-env env class (``class X(MaxAccelEnvMixin, IntersectionEnv)``)
and only overrides methods; highway-env's classes are never modified.

Config keys added (see docs/envs.md):

``acceleration_limits``  ``"realistic"`` (default) or ``"stock"`` (highway-env exactly): the ego's limits
``traffic_acceleration_limits``  ``"same"`` (default: as ``acceleration_limits``), ``"stock"`` or
                         ``"realistic"``: the traffic's limits, apart from the ego's
``acceleration_model``   the limits model of the realistic bound: ``"envelope"`` (default,
                         :data:`envs.accel_limits.DEFAULT_MODEL`), ``"gear_spline"`` or ``"eq3"``
                         (:data:`dynamics.limits.MODELS`, :class:`envs.accel_limits.LimitsRegistry`)
``limits_files``         ``{"V1": path, ...}`` overrides the packaged coefficient files
``ego``                  ``{"category": "V1", "load_kg": 0 | [low, high]}``
``traffic_mix``          ``{"V1": {"share": .6, "load_kg": [0, 300]}, ...}``
``grade``                see :class:`envs.grade.GradeSpec`; drawn once per episode
``surface_mu``           peak tyre-road friction coefficient [-]

The traffic's braking bound per ``traffic_acceleration_limits`` mode: stock, highway-env's own (its
IDM traffic clipped at +-6 m/s², highway-env 1.12.1 ``IDMVehicle.ACC_MAX``); realistic,
-(min(b_brake, μ g cos α) + g sin α), b_brake the category's ``brake_decel_mps2``
(:mod:`envs.categories`: cars 8 m/s², V3 5 m/s²). A grade is drawn when either mode is realistic,
and the ego's category sample too, so the traffic's random draws do not depend on the ego's mode.

``configure`` checks the whole config before highway-env sees any of it: highway-env's own keys
through the env's :attr:`MaxAccelEnvMixin.CONFIG_SCHEMA` (:mod:`envs.highway_config`), these keys
here, ``other_vehicles_type`` against the env's allow-list (:attr:`MaxAccelEnvMixin.TRAFFIC_CLASSES`).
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
from envs.bounded_vehicle import BOUNDED_TRAFFIC, BoundedVehicleMixin
from envs.bounds import FittedUse, VehicleBound, check_fitted_domains, check_mode, check_surface_mu, traffic_mode
from envs.categories import (
    DEFAULT_SURFACE_MU,
    DEFAULT_TRAFFIC_MIX,
    CategoryChoice,
    VehicleCategory,
    parse_ego,
    parse_traffic_mix,
)
from envs.checks import show
from envs.grade import GradeSpec, draw_grade_overlay
from envs.highway_config import HighwayConfigSchema

#: the maxaccel config keys of the highway-env family (parsed by :class:`_Parsed` and the traffic check)
#: the part of every highway-env family env's spec sheet (class docstring) that the mixin defines,
#: appended by :func:`with_limits_spec`
LIMITS_SPEC = """
    ``traffic_acceleration_limits``: ``"same"`` (default: as ``acceleration_limits``), ``"stock"`` or
    ``"realistic"``: the traffic's limits apart from the ego's; braking bounds: :mod:`envs.limits_env`.

    ``acceleration_model`` (realistic mode): ``"envelope"`` (default; the best audit figures, docs/validation.md),
    ``"gear_spline"`` or ``"eq3"`` (to reproduce the paper); the models: :mod:`envs.accel_limits`.

    **Info**: highway-env's keys plus ``acceleration_limits``, ``traffic_acceleration_limits`` (resolved),
    ``acceleration_model``, ``surface_mu``, ``raw_command_mps2``, ``applied_acceleration_mps2``,
    ``a_max_mps2``, ``grade_pct``, ``ego_category``, ``ego_load_kg``.
"""


def with_limits_spec(cls: type) -> type:
    """Class decorator: put :data:`LIMITS_SPEC` into the env's spec sheet, before its version history."""
    head, marker, tail = (cls.__doc__ or "").partition("    **Version history**")
    cls.__doc__ = head.rstrip() + "\n" + LIMITS_SPEC + ("\n" + marker + tail if marker else "")
    return cls


MAXACCEL_KEYS = ("acceleration_limits", "traffic_acceleration_limits", "acceleration_model", "limits_files", "ego",
                 "traffic_mix", "grade", "surface_mu", "other_vehicles_type")


class _Parsed:
    """Validated view of the maxaccel config keys."""

    def __init__(self, config: Mapping[str, Any], registry: LimitsRegistry | None) -> None:
        self.mode = check_mode(config["acceleration_limits"])  #: the ego's limits
        #: the traffic's limits, ``traffic_acceleration_limits`` resolved: "stock" | "realistic"
        self.traffic_mode = traffic_mode(config["traffic_acceleration_limits"], self.mode)
        self.model = check_model(config["acceleration_model"])
        self.ego: CategoryChoice = parse_ego(config["ego"])
        self.mix: CategoryChoice = parse_traffic_mix(config["traffic_mix"])
        self.grade: GradeSpec = GradeSpec.parse(config["grade"])
        self.surface_mu = check_surface_mu(config["surface_mu"])
        self.registry = registry if registry is not None else LimitsRegistry(config["limits_files"], self.model)
        if self.any_realistic:
            self._check_domains()

    @property
    def any_realistic(self) -> bool:
        """The ego or the traffic has realistic limits: the episode draws a grade and its ego sample."""
        return "realistic" in (self.mode, self.traffic_mode)

    def _check_domains(self) -> None:
        """Loads and grades of every category with realistic limits the ego or the traffic can draw, in the
        fitted domain."""
        grades = self.grade.extent_pct()
        choices = [c for c, m in ((self.ego, self.mode), (self.mix, self.traffic_mode)) if m == "realistic"]
        uses = [FittedUse("load_kg", cat, load, grades) for choice in choices for cat, load in choice.drawable()]
        check_fitted_domains(self.registry, uses, "grade", self.surface_mu)


class MaxAccelEnvMixin:
    """Realistic acceleration limits and grade for a highway-env env. See module docstring."""

    #: highway-env traffic class path -> our bounded class path for this env
    TRAFFIC_CLASSES: dict[str, str] = BOUNDED_TRAFFIC
    DEFAULT_TRAFFIC_CLASS = "envs.bounded_vehicle.BoundedIDMVehicle"
    #: highway-env's config keys of this env and their checks
    CONFIG_SCHEMA: HighwayConfigSchema

    config: dict[str, Any]
    road: Any
    controlled_vehicles: list[Any]
    np_random: np.random.Generator
    viewer: Any
    render_mode: str | None
    enable_auto_render: bool
    _mx: _Parsed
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
                "ego": {"category": "V1", "load_kg": 0.0},
                "traffic_mix": copy.deepcopy(DEFAULT_TRAFFIC_MIX),
                "grade": {"distribution": "fixed", "grade_pct": 0.0, "lanes": "all"},
                "surface_mu": DEFAULT_SURFACE_MU,
                "other_vehicles_type": cls.DEFAULT_TRAFFIC_CLASS,
            }
        )
        return config

    # ---------------------------------------------------------------- configuration
    def configure(self, config: Mapping[str, Any] | None) -> None:
        """Check ``config`` in full (ConfigError, nothing changed), then apply it."""
        update = {} if config is None else config
        if not isinstance(update, Mapping):
            raise ConfigError("config", f"must be a mapping of config keys, got {show(update)}")
        candidate = {**self.config, **update}
        self.CONFIG_SCHEMA.check(candidate, MAXACCEL_KEYS)
        traffic = self._traffic_class(candidate["other_vehicles_type"])
        previous = getattr(self, "_mx", None)
        keep = previous is not None and "limits_files" not in update and "acceleration_model" not in update
        parsed = _Parsed(candidate, previous.registry if keep and previous is not None else None)
        road = getattr(self, "road", None)
        if road is not None:
            parsed.grade.check_edges(road.network)
        super().configure(update)  # type: ignore[misc]
        self.config["other_vehicles_type"] = traffic
        self._mx = parsed

    def _traffic_class(self, value: Any) -> str:
        """Config ``other_vehicles_type``: a path on this env's allow-list (:attr:`TRAFFIC_CLASSES`, both
        sides) as the path of our bounded class. Nothing is imported by a name from the config."""
        allowed = {**{path: path for path in self.TRAFFIC_CLASSES.values()}, **self.TRAFFIC_CLASSES}
        if not isinstance(value, str) or value not in allowed:
            raise ConfigError("other_vehicles_type", f"{show(value)} is not one of {sorted(allowed)}")
        return allowed[value]

    def set_limits(
        self,
        acceleration_limits: str | None = None,
        grade: dict[str, Any] | None = None,
        ego: dict[str, Any] | None = None,
        traffic_mix: dict[str, Any] | None = None,
        limits_files: dict[str, str] | None = None,
        surface_mu: float | None = None,
        acceleration_model: str | None = None,
        traffic_acceleration_limits: str | None = None,
    ) -> None:
        """Change the ego's or the traffic's limit mode, limits model, grade distribution, ego/traffic categories
        or files between episodes.

        Takes effect at the next ``reset()``. Validated at once (ConfigError, config unchanged).
        Usable through ``vec_env.env_method("set_limits", acceleration_limits="stock")``.
        """
        updates = {
            key: value
            for key, value in (
                ("acceleration_limits", acceleration_limits),
                ("grade", grade),
                ("ego", ego),
                ("traffic_mix", traffic_mix),
                ("limits_files", limits_files),
                ("surface_mu", surface_mu),
                ("acceleration_model", acceleration_model),
                ("traffic_acceleration_limits", traffic_acceleration_limits),
            )
            if value is not None
        }
        self.configure(updates)

    @property
    def acceleration_limits(self) -> str:
        """The active mode, ``"stock"`` or ``"realistic"``."""
        return self._mx.mode

    @property
    def traffic_acceleration_limits(self) -> str:
        """The traffic's active mode (``traffic_acceleration_limits`` resolved), ``"stock"`` or ``"realistic"``."""
        return self._mx.traffic_mode

    @property
    def acceleration_model(self) -> str:
        """The active limits model (:data:`dynamics.limits.MODELS`), e.g. ``"envelope"``."""
        return self._mx.model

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
        """Give each ego its category, load and bound (the ego has realistic limits). The ego's sample is drawn
        whenever the ego or the traffic has realistic limits, so the traffic's draws after it do not depend
        on the ego's mode."""
        if not self._mx.any_realistic:
            return
        for ego in self.controlled_vehicles:
            cat, load = self._mx.ego.sample(self._rng)
            if self._mx.mode == "realistic":
                ego.set_bound(self._make_bound(cat, load))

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

    def render(self) -> Any:
        """highway-env's rendering plus the grade overlay (lane colour + annotation)."""
        if self.render_mode is None or not self._mx.any_realistic:
            return super().render()  # type: ignore[misc]
        from highway_env.envs.common.graphics import EnvViewer

        if self.viewer is None:
            self.viewer = EnvViewer(self)
        self.enable_auto_render = True
        self.viewer.display()
        draw_grade_overlay(self.viewer.sim_surface, self.road)
        if not self.viewer.offscreen:
            import pygame

            self.viewer.screen.blit(self.viewer.sim_surface, (0, 0))
            pygame.display.flip()
            self.viewer.handle_events()
        if self.render_mode == "rgb_array":
            return self.viewer.get_image()
        return None
