"""Comparisons with published real-vehicle data: passenger cars and the tractor-semitrailer."""
