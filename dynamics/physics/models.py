"""Model dispatch: one integrator loop serves every vehicle model.

Every model's state vector has the same shape of layout: ``n_q`` generalized coordinates, their
``n_q`` velocities, one transient-slip state per axle, then ``N_ENERGY`` energy integrals [J]
(drive work at the wheels, aerodynamic, rolling, tyre-slip, damping and brake dissipation). The
longitudinal position of the (first) body is coordinate 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dynamics.physics.driveline import driveline_switch, update_driveline
from dynamics.physics.kernels import kernel
from dynamics.physics.layout import C_E_SHIFT, D_V
from dynamics.physics.model_car import N_Q as CAR_N_Q
from dynamics.physics.model_car import car_rhs, mechanical_energy
from dynamics.physics.model_truck import truck_energy, truck_rhs

MODEL_CAR = 0
#: the 18-DOF tractor-semitrailer of dynamics.physics.model_truck
MODEL_TRUCK = 1
N_ENERGY = 6


@dataclass(frozen=True)
class ModelSetup:
    """Everything the kernels need for one run of model ``model`` (MODEL_CAR, ...)."""

    model: int
    n_q: int
    p: NDArray[np.float64]
    rpm_tab: NDArray[np.float64]
    torque_tab: NDArray[np.float64]
    ratios: NDArray[np.float64]
    y0: NDArray[np.float64]
    ctrl0: NDArray[np.float64]
    kappa_peak: float
    total_mass_kg: float
    driven_static_load_n: float
    #: largest fixed RK4 step [s] for which the model's stiffest mode is stable (see auto_step_s)
    max_step_s: float = 0.01


@kernel
def model_rhs(model: int, t: float, y: np.ndarray, p: np.ndarray, rpm_tab: np.ndarray, tq_tab: np.ndarray,
              ratios: np.ndarray, ctrl: np.ndarray, dy: np.ndarray, diag: np.ndarray) -> None:
    """Right-hand side of model ``model`` (see the module constants)."""
    if model == MODEL_TRUCK:
        truck_rhs(t, y, p, rpm_tab, tq_tab, ratios, ctrl, dy, diag)
    else:
        car_rhs(t, y, p, rpm_tab, tq_tab, ratios, ctrl, dy, diag)
        diag[D_V] = y[CAR_N_Q]


@kernel
def model_energy(model: int, y: np.ndarray, p: np.ndarray, ratios: np.ndarray, ctrl: np.ndarray) -> float:
    """Kinetic + gravitational + elastic energy [J] of model ``model`` in driveline state ``ctrl``."""
    if model == MODEL_TRUCK:
        return truck_energy(y, p, ratios, ctrl)
    return mechanical_energy(y, p, ratios, ctrl)


@kernel
def advance_driveline(model: int, t: float, y: np.ndarray, p: np.ndarray, rpm_tab: np.ndarray,
                      tq_tab: np.ndarray, ratios: np.ndarray, ctrl: np.ndarray, diag: np.ndarray) -> bool:
    """Run the driveline state machine; book the kinetic energy that re-coupling inertias at a new
    speed ratio dissipates in the clutch / synchronizers (wheel speeds are kept) in
    ``ctrl[C_E_SHIFT]`` (negative: energy the engine's flywheel brought in). True if it changed."""
    if driveline_switch(t, y, p, rpm_tab, tq_tab, ratios, ctrl, diag) < 0.0:
        return False
    e_before = model_energy(model, y, p, ratios, ctrl)
    if not update_driveline(t, y, p, rpm_tab, tq_tab, ratios, ctrl, diag):
        return False
    ctrl[C_E_SHIFT] += e_before - model_energy(model, y, p, ratios, ctrl)
    return True
