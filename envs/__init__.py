"""maxaccel environments: highway-env envs with realistic acceleration limits and road grade.

Importing this package registers the Gymnasium ids (idempotent):

* ``maxaccel/Intersection-v0``  counterpart of highway-env ``intersection-v2``
* ``maxaccel/HighwayFast-v0``   counterpart of highway-env ``highway-fast-v0``
* ``maxaccel/IntersectionDeparture-v0``  departure from a minor-road stop line (own simulator, :mod:`envs.departure`)

``gym.make("envs:maxaccel/Intersection-v0")`` imports this package first, so subprocess vector
workers find the ids too. Layering: this package uses ``dynamics.limits``/``dynamics.errors``,
gymnasium, highway-env and numpy only; it never runs the vehicle simulator.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

ENV_IDS = ("maxaccel/Intersection-v0", "maxaccel/HighwayFast-v0", "maxaccel/IntersectionDeparture-v0")

_ENTRY_POINTS = {
    "maxaccel/Intersection-v0": "envs.intersection:MaxAccelIntersectionEnv",
    "maxaccel/HighwayFast-v0": "envs.highway:MaxAccelHighwayFastEnv",
    "maxaccel/IntersectionDeparture-v0": "envs.departure.env:IntersectionDepartureEnv",
}


def _register() -> None:
    import highway_env  # noqa: F401  (registers highway-env's own ids, which ours are compared with)

    for env_id, entry_point in _ENTRY_POINTS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)


_register()

__all__ = ["ENV_IDS"]
