# V2 envelope grid: the tabulated envelope model, the environments' default limits model
# (`maxaccel envelope`, dynamics/commands/envelope.py; docs/fitting.md, "The envelope model").
# One full-throttle speed-up from standstill per slope × load × surface.
vehicle: v2_pc_ci            # preset passed to dynamics.load_vehicle
category: V2
# The slope domain the environments check grades against (envs.bounds.check_fitted_domains): the
# fitted domain of the packaged Eq. 3 file limits_v2.json, −6…+10° (−10.5…+17.6 %, the grid of the
# paper's V2 sweep, configs/sweeps/v2.yaml). 0.5° steps: half the sweep's, so that the table is
# linear in the slope over cells of 0.5° only.
slopes_deg: {start: -6, stop: 10, step: 0.5}
# 0…the vehicle's payload_max_kg (390 kg, configs/vehicles/v2_pc_ci.yaml), the load domain of
# limits_v2.json; 5 values (every 97.5 kg), interpolated linearly in 1 / (m_0 + m_d) in between.
loads_kg: {start: 0, stop: payload, num: 5}
# The four Magic Formula presets (dynamics.vehicle.surfaces): peak μ 1.0, 0.82, 0.3, 0.1; the table
# is linear in μ between them and clamped to 0.1…1.0 outside.
surfaces: [dry_asphalt, wet_asphalt, snow, ice]
# Top speed + margin: the force-balance top speed is 49.3 m/s on the flat and 50.2 m/s on −6°
# (dynamics.steady_top_speed_mps, empty and full); 52 m/s lies above them, so the table's last
# column is past top speed (<= 0) and faster queries are clamped to it.
v_max_mps: 52
