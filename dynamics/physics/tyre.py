"""Longitudinal tyre force: Pacejka Magic Formula with a load-dependent peak, or Dugoff."""

from __future__ import annotations

import math

import numpy as np

from dynamics.physics.kernels import kernel
from dynamics.physics.layout import (
    MF_B,
    MF_C,
    MF_D,
    MF_E,
    PDX2,
    SLIP_SCALE,
    TYRE_MODEL,
)


@kernel
def peak_coefficient(fz: float, fz0: float, p: np.ndarray) -> float:
    """Load-dependent peak adhesion μ(F_z) = D·(1 + p_Dx2·(F_z − F_z0)/F_z0) (dimensionless)."""
    return p[MF_D] * (1.0 + p[PDX2] * (fz - fz0) / fz0)


@kernel
def tyre_fx(kappa: float, fz: float, fz0: float, p: np.ndarray) -> float:
    """Longitudinal tyre force [N] of an axle at slip ``kappa`` and vertical load ``fz`` [N].

    Pacejka Magic Formula with a load-dependent peak (``p[TYRE_MODEL] == 0``) or Dugoff with the
    same slip stiffness and peak (``== 1``).
    """
    if fz <= 0.0:
        return 0.0
    mu = peak_coefficient(fz, fz0, p)
    b = p[MF_B] * p[SLIP_SCALE]
    if p[TYRE_MODEL] == 0.0:
        bk = b * kappa
        return fz * mu * math.sin(p[MF_C] * math.atan(bk - p[MF_E] * (bk - math.atan(bk))))
    c_kappa = b * p[MF_C] * mu * fz
    ak = abs(kappa)
    if ak < 1e-12:
        return c_kappa * kappa
    lam = mu * fz * (1.0 + ak) / (2.0 * c_kappa * ak)
    f = (2.0 - lam) * lam if lam < 1.0 else 1.0
    return c_kappa * kappa / (1.0 + ak) * f


