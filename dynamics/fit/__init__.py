"""Fitting a_max(v, slope, load): Eq. 3 with Eq. 4's error, its exact minimum and floor, gear_spline, Table 1."""
