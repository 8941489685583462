"""Road-surface presets for the longitudinal Magic Formula, with their sources.

The peak coefficient D is the peak adhesion μ_peak of the surface at the tyre's nominal load; the
tyre's load sensitivity scales it with vertical load (:mod:`dynamics.physics.tyre`).
"""

from __future__ import annotations

import math

from dynamics.errors import ConfigError
from dynamics.vehicle.params import Surface

_SIMSCAPE = (
    "MathWorks Simscape Driveline, 'Tire (Magic Formula)' block, preset coefficient table "
    "(https://www.mathworks.com/help/sdl/ref/tiremagicformula.html)"
)

SURFACES: dict[str, Surface] = {
    # B, C, D, E for dry tarmac: MathWorks Simscape preset (see _SIMSCAPE).
    "dry_asphalt": Surface("dry_asphalt", b=10.0, c=1.9, d=1.0, e=0.97, source=_SIMSCAPE),
    # Wet tarmac: MathWorks Simscape preset (see _SIMSCAPE). Peak μ 0.82 sits inside the 0.5-0.8
    # range of Wong, Theory of Ground Vehicles, 4th ed. (2008), Table 1.4.
    "wet_asphalt": Surface("wet_asphalt", b=12.0, c=2.3, d=0.82, e=1.0, source=_SIMSCAPE),
    # Snow: MathWorks Simscape preset (see _SIMSCAPE). Packed snow μ 0.2-0.3: Wong (2008), Table 1.4.
    "snow": Surface("snow", b=5.0, c=2.0, d=0.3, e=1.0, source=_SIMSCAPE),
    # Ice: MathWorks Simscape preset (see _SIMSCAPE). Ice μ 0.05-0.15: Wong (2008), Table 1.4.
    "ice": Surface("ice", b=4.0, c=2.0, d=0.1, e=1.0, source=_SIMSCAPE),
}


def get_surface(name: str) -> Surface:
    """Return the preset named ``name`` or raise a ConfigError naming the known presets."""
    try:
        return SURFACES[name]
    except KeyError:
        raise ConfigError("surface", f"unknown surface {name!r}; one of {', '.join(SURFACES)}") from None


def magic_formula_shape(kappa: float, b: float, c: float, e: float) -> float:
    """Normalized Magic Formula sin(C·atan(Bκ − E(Bκ − atan Bκ))) (dimensionless)."""
    bk = b * kappa
    return math.sin(c * math.atan(bk - e * (bk - math.atan(bk))))


def peak_slip(surface: Surface) -> float:
    """Longitudinal slip κ at which the Magic Formula force peaks (golden-section search)."""
    lo, hi = 1e-4, 1.0
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(80):
        m1 = hi - ratio * (hi - lo)
        m2 = lo + ratio * (hi - lo)
        if magic_formula_shape(m1, surface.b, surface.c, surface.e) < magic_formula_shape(
            m2, surface.b, surface.c, surface.e
        ):
            lo = m1
        else:
            hi = m2
    return 0.5 * (lo + hi)
