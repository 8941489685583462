"""Episode metrics and the per-step reward of ``maxaccel/IntersectionDeparture-v0``.

:class:`EpisodeMetrics` holds the running values the info reports (final at the last step);
:class:`StepTally` what one policy step accumulates over its simulation frames; :func:`step_reward`
the reward of one policy step (terms in the env docstring).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from envs.departure.config import RewardWeights


@dataclass
class StepTally:
    """What one policy step accumulates over its frames."""

    start_front_m: float  #: ego front bumper route coordinate at the start of the step [m]
    jerk_sq_dt: float = 0.0  #: sum over frames of jerk² x dt [m²/s⁵]
    max_imposed_decel_mps2: float = 0.0  #: largest deceleration the ego imposed on a priority vehicle [m/s²]


@dataclass
class EpisodeMetrics:
    """Running values of one episode."""

    crashed: bool = False  #: the ego overlapped a priority or queue vehicle
    red_light_violation: bool = False  #: the ego entered the major road before green
    arrived: bool = False  #: the ego's front bumper reached the configured exit
    time_to_clear_s: float = math.nan  #: time at which the ego's rear passed the junction area [s] (NaN: not yet)
    max_imposed_decel_mps2: float = 0.0  #: largest deceleration the ego imposed on a priority vehicle [m/s²]
    jerk_sq_sum: float = 0.0  #: sum over frames of the ego's jerk² [m²/s⁶]
    frames: int = 0  #: simulation frames so far
    traffic_crashes: int = 0  #: overlaps among traffic (priority and queue vehicles)

    @property
    def failed(self) -> bool:
        """A crash or a red-light violation."""
        return self.crashed or self.red_light_violation

    @property
    def ended(self) -> bool:
        """A crash, a red-light violation or the arrival: the episode terminates."""
        return self.crashed or self.red_light_violation or self.arrived

    @property
    def jerk_rms_mps3(self) -> float:
        """RMS of the ego's jerk over all frames so far [m/s³] (0 before the first frame)."""
        return float(math.sqrt(self.jerk_sq_sum / self.frames)) if self.frames else 0.0

    def info(self, t_s: float) -> dict[str, Any]:
        """The info entries of these metrics at episode time ``t_s`` [s]."""
        cleared = not math.isnan(self.time_to_clear_s)
        return {
            "traffic_crashes": int(self.traffic_crashes),
            "elapsed_s": float(t_s),
            "is_success": bool(self.arrived and not self.crashed),
            "crashed": bool(self.crashed),
            "red_light_violation": bool(self.red_light_violation),
            "cleared": cleared,
            # never cleared: the elapsed episode time, a censored value of its own name (NaN would
            # break gymnasium's reset-determinism check); the metric time_to_clear_s is agents.evaluate's
            "clear_or_elapsed_s": float(self.time_to_clear_s if cleared else t_s),
            "max_decel_imposed_mps2": float(self.max_imposed_decel_mps2),
            "jerk_rms": self.jerk_rms_mps3,
        }


def step_reward(weights: RewardWeights, tally: StepTally, progress_m: float, route_span_m: float, policy_hz: int,
                metrics: EpisodeMetrics) -> float:
    """The reward of one policy step.

    ``progress_m``: the distance [m] the ego's front bumper drove this step (up to the exit);
    ``route_span_m``: from its start to the exit [m]; ``policy_hz``: policy frequency [Hz]."""
    w = weights
    reward = w.progress * progress_m / route_span_m
    reward += w.time / policy_hz + w.jerk * tally.jerk_sq_dt
    reward += w.imposed_decel * max(0.0, tally.max_imposed_decel_mps2 - w.imposed_decel_threshold_mps2)
    if metrics.failed:
        reward += w.collision
    elif metrics.arrived:
        reward += w.arrival
    return float(reward)
