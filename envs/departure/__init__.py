"""``maxaccel/IntersectionDeparture-v0``: depart from a minor-road stop line into crossing traffic.

One simulator, a batched core compiled with numba (:mod:`~.core`): the Gymnasium env is a batch of one,
the vector env a batch of many. One module per job:

============================  ===========================================================================
:mod:`~.config`               config defaults, validation (:class:`DepartureSettings`), reward weights
:mod:`~.conditions`           the config between episodes: explicit keys, split beneath, ``set_conditions``
:mod:`~.env`                  the gymnasium env :class:`IntersectionDepartureEnv`, a batch of one of the core
:mod:`~.vector`               :class:`DepartureVectorEnv`, a Gymnasium ``VectorEnv`` over the core (auto-reset)
:mod:`~.core`                 the batched core: reset (the draws), the frame loop, reward, observation, info
:mod:`~.state`                the struct-of-arrays state of a batch of episodes, its fields and capacities
:mod:`~.road`                 junction geometry, routes, conflict areas, signal timing, sight lines
:mod:`~.traffic`              priority lanes (IDM, reaction, bounds), route vehicles, collisions; their views
:mod:`~.arrivals`             priority-road arrivals: the draws (records), pre-placement, spawning
:mod:`~.queue`                the minor-road queue ahead of the ego
:mod:`~.bound_tables`         a_max and the braking bound inside the frame loop, from the coefficient files
:mod:`~.observation`          the observation vector
:mod:`~.kinematics`           highway-env's ``Kinematics`` observation from the core's arrays
:mod:`~.actions`              the action types: the env's own and highway-env's longitudinal ones
:mod:`~.metrics`              episode metrics, safety measures and the per-step reward
:mod:`~.splits`               the official splits and the seed spaces
:mod:`~.render`               ``rgb_array`` top view and the ``human`` window
:mod:`~.jit`                  the kernels' decorator and their on-disk cache
============================  ===========================================================================
"""

from __future__ import annotations

from envs.departure.config import DEFAULT_CONFIG, DISCRETE_LEVELS, DepartureSettings, RewardWeights
from envs.departure.env import IntersectionDepartureEnv
from envs.departure.vector import DepartureVectorEnv

__all__ = ["DEFAULT_CONFIG", "DISCRETE_LEVELS", "DepartureSettings", "DepartureVectorEnv", "IntersectionDepartureEnv",
           "RewardWeights"]
