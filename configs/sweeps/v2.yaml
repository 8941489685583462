# V2: passenger car with CI engine (paper section 4). Sized for N ≈ 2948 dry samples (paper Tab. 1).
# The "fit" block is what Eq. 3 is fitted to (dry asphalt; the paper drops the surface as a variable);
# the "surfaces" block feeds the paper's Fig. 3 (a(v) on dry, wet, snow and ice).
name: v2
category: V2
vehicle: v2_pc_ci            # preset passed to dynamics.load_vehicle
integrator: compiled
sampling:                    # see dynamics/sim/sampling.py and docs/fitting.md
  v_step_mps: 1.0
  v_launch_mps: 3.0
  shift_settle_s: 0.2
blocks:
  - name: fit
    surface: [dry_asphalt]
    slope_deg: {start: -6, stop: 10, step: 1}
    load_kg: {start: 0, stop: payload, num: 5}
  - name: surfaces
    surface: [dry_asphalt, wet_asphalt, snow, ice]
    slope_deg: [0, 4]
    load_kg: [0, payload]
