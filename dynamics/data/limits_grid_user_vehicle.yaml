# The default grid of `maxaccel limits` for a vehicle of your own (dynamics/commands/limits.py):
# one file, two sections, at the resolution of the packaged cars' grids (configs/envelope/v1.yaml and
# the fit block of configs/sweeps/v1.yaml): 660 envelope runs and 85 sweep runs, about a minute for a
# car on 2 cores (docs/model.md, "A limits file for your own vehicle"). Pass --grid for another.

# The environments' default model, the tabulated envelope (`maxaccel envelope`; format of
# configs/envelope/*.yaml without vehicle and category). One full-throttle speed-up from standstill
# per slope × load × surface.
envelope:
  # the grade range of the packaged cars' grids, −6…+10° (−10.5…+17.6 %), in 0.5° steps
  slopes_deg: {start: -6, stop: 10, step: 0.5}
  # 0…the vehicle's payload_max_kg in 5 values; linear in 1 / (m_0 + m_d) between them
  loads_kg: {start: 0, stop: payload, num: 5}
  # the four Magic Formula presets, peak μ 1.0, 0.82, 0.3, 0.1 (dynamics.vehicle.surfaces)
  surfaces: [dry_asphalt, wet_asphalt, snow, ice]
  # the vehicle's top speed on the steepest downgrade (empty or full) + 2 m/s, so the table's last
  # column lies past top speed
  v_max_mps: auto

# The paper's Eq. 3 and the gear_spline model, fitted to dry-asphalt runs (`maxaccel sweep` and
# `maxaccel fit`; format of configs/sweeps/*.yaml without name, category and vehicle).
sweep:
  integrator: compiled
  sampling:                    # dynamics/sim/sampling.py, docs/fitting.md
    v_step_mps: 1.0
    v_launch_mps: 3.0
    shift_settle_s: 0.2
  blocks:
    - name: fit
      surface: [dry_asphalt]
      slope_deg: {start: -6, stop: 10, step: 1}
      load_kg: {start: 0, stop: payload, num: 5}
