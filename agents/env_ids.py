"""Which Gymnasium ids ``maxaccel`` builds, and which env kwargs it passes on: nothing is imported by name
from a config file, a run folder or the command line.

``gym.make("module:Id")`` imports ``module`` before anything is checked, and building an id imports
its entry point. So every env id that reaches ``gym.make`` from outside the code (a training file, an
env-config file, a run's ``run.json``, a shipped policy's JSON) must be one of the **allowed ids**:
the ids whose registered entry point lives in the ``envs`` package (``maxaccel/Intersection-v0``,
``maxaccel/HighwayFast-v0``, ``maxaccel/IntersectionDeparture-v0``) or in ``highway_env``
(``highway-v0``, ``highway-fast-v0``, ``intersection-v2``, ``merge-v0``, ``roundabout-v0``, …).
``envs:maxaccel/…`` is accepted as the same id. Env kwargs are ``config`` (a mapping, validated by
the env itself) and ``render_mode`` only.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dynamics.errors import ConfigError

#: the packages whose registered envs may be built
ALLOWED_ENTRY_PACKAGES = ("envs", "highway_env")
#: the env kwargs passed to ``gym.make`` (both envs families take exactly these)
ENV_KWARGS_KEYS = ("config", "render_mode")
#: render modes of an evaluated or trained env (``human`` opens a window; only the demo's GIF renders)
RENDER_MODES = (None, "rgb_array")


def allowed_env_ids() -> tuple[str, ...]:
    """The registered ids whose entry point is in one of :data:`ALLOWED_ENTRY_PACKAGES`, sorted."""
    import gymnasium as gym

    import envs  # noqa: F401  (registers the maxaccel ids and, through highway_env, highway-env's)

    allowed = []
    for env_id, spec in gym.registry.items():
        entry = spec.entry_point
        if isinstance(entry, str) and entry.split(":")[0].split(".")[0] in ALLOWED_ENTRY_PACKAGES:
            allowed.append(env_id)
    return tuple(sorted(allowed))


def check_env_id(value: Any, field: str) -> str:
    """``value`` as an allowed env id (``envs:`` prefix removed); ConfigError naming ``field`` otherwise."""
    from envs import ENV_IDS

    if not isinstance(value, str):
        raise ConfigError(field, f"must be an env id such as {ENV_IDS[-1]}, got {type(value).__name__}")
    env_id = value.removeprefix("envs:")
    if env_id not in allowed_env_ids():
        raise ConfigError(field, f"{value[:80]!r} is not an allowed env id (modules are never imported by name): "
                          f"one of {', '.join(ENV_IDS)} or a highway-env id such as highway-v0")
    return env_id


def check_env_kwargs(value: Any, field: str) -> dict[str, Any]:
    """``value`` as env kwargs: a mapping with ``config`` (a mapping) and ``render_mode`` only."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ConfigError(field, f"must be a mapping with {' and/or '.join(ENV_KWARGS_KEYS)}, "
                          f"got {type(value).__name__}")
    for key in value:
        if key not in ENV_KWARGS_KEYS:
            raise ConfigError(f"{field}.{str(key)[:40]}", f"unknown env kwarg; allowed: {', '.join(ENV_KWARGS_KEYS)}")
    config = value.get("config")
    if config is not None and not (isinstance(config, Mapping) and all(isinstance(k, str) for k in config)):
        raise ConfigError(f"{field}.config", "must be a mapping of config keys to values")
    if value.get("render_mode") not in RENDER_MODES:
        raise ConfigError(f"{field}.render_mode", f"must be one of {RENDER_MODES}")
    return {k: (dict(v) if k == "config" else v) for k, v in value.items() if v is not None}
