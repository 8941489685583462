"""Pure force-balance kernels: tyre, driveline, powertrain, the car and truck equations of motion, the index layout."""
