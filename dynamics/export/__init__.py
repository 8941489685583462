"""Fitted limits in other simulators' formats: SUMO and PTV Vissim."""
