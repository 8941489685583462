# A tiny grid for `maxaccel limits --grid` (dynamics/commands/limits.py): enough to try the command and the
# environments out in seconds, far too coarse for results. Envelope: 3 slopes x 2 loads x 2 surfaces = 12
# speed-ups from standstill; Eq. 3 and gear_spline: 3 slopes x 2 loads = 6 dry runs (3-6 s for a van on a
# shared 2-core machine once the simulator is compiled, 13 s with its first compile, 2026-12-15; README, "From a
# spec sheet to your vehicle in traffic").
# For a file to use, take the default grid dynamics/data/limits_grid_user_vehicle.yaml (660 + 85 runs).
envelope:
  slopes_deg: [-6, 0, 6]          # −10.5, 0, +10.5 %; linear between them
  loads_kg: [0, payload]          # empty and the vehicle's payload_max_kg
  surfaces: [dry_asphalt, snow]   # peak μ 1.0 and 0.3 (dynamics.vehicle.surfaces); linear in μ between them
  v_max_mps: auto                 # top speed on the steepest downgrade + 2 m/s
sweep:
  blocks:
    - {name: fit, surface: [dry_asphalt], slope_deg: [-6, 0, 6], load_kg: [0, payload]}
