"""maxaccel.dynamics: planar multibody vehicle physics, speed-up manoeuvres and fitted limits.

This package never imports gymnasium, highway-env, stable-baselines3 or torch.
"""

from dynamics.errors import ConfigError
from dynamics.limits import AccelerationLimits, load_limits
from dynamics.physics.powertrain import steady_top_speed_mps, traction_characteristic
from dynamics.sim.manoeuvre import MODEL_VERSION, SpeedUpResult, model_version, simulate_speed_up
from dynamics.vehicle.loader import load_vehicle
from dynamics.vehicle.params import Vehicle

__all__ = [
    "MODEL_VERSION",
    "AccelerationLimits",
    "ConfigError",
    "SpeedUpResult",
    "Vehicle",
    "load_limits",
    "load_vehicle",
    "model_version",
    "simulate_speed_up",
    "steady_top_speed_mps",
    "traction_characteristic",
]
