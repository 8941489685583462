"""``maxaccel/IntersectionDeparture-v0``: depart from a minor-road stop line into crossing traffic.

One module per job:

============================  ===========================================================================
:mod:`~.config`               config defaults, validation (:class:`DepartureSettings`), reward weights
:mod:`~.env`                  the gymnasium env :class:`IntersectionDepartureEnv` (reset, step, info)
:mod:`~.road`                 junction geometry, routes, conflict areas, signal timing, grade along routes
:mod:`~.traffic`              priority lanes (vectorized IDM, bounds), route vehicles, collisions
:mod:`~.arrivals`             priority-road arrivals (pre-placement, spawning)
:mod:`~.queue`                the minor-road queue ahead of the ego
:mod:`~.observation`          the observation vector
:mod:`~.metrics`              episode metrics and the per-step reward
:mod:`~.render`               ``rgb_array`` top view
============================  ===========================================================================
"""

from __future__ import annotations

from envs.departure.config import DEFAULT_CONFIG, DISCRETE_LEVELS, DepartureSettings, RewardWeights
from envs.departure.env import IntersectionDepartureEnv

__all__ = ["DEFAULT_CONFIG", "DISCRETE_LEVELS", "DepartureSettings", "IntersectionDepartureEnv", "RewardWeights"]
