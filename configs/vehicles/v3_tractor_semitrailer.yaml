# V3: heavy-duty 6x4 tractor with a 3-axle semitrailer (paper's third vehicle), 12-speed AMT.
# Loaded variant: load_kg = trailer.payload_kg (40 t gross combination mass); unloaded: load_kg = 0.
# Powertrain and masses: the project's V3 specification (a Volvo FH 460-class tractor: 338 kW, 2300 N·m,
# 12-speed I-Shift-type AMT); the gear ratios and the final drive are that specification's figures and were not
# checked against a manufacturer data sheet in the search corpus (see docs/validation.md, "Tractor-
# semitrailer (V3): 18-DOF constrained simulator"). Everything not given here comes from dynamics/vehicle/defaults_truck.py
# (Chrono Kraz geometry, VECTO inertias and shift times, Chrono 315/80R22.5 tyre), each with its source.
name: v3_tractor_semitrailer
category: truck_semitrailer
engine:
  fuel: diesel              # V3 specification
  max_power_kw: 338         # V3 specification (460 hp class)
  max_power_rpm: 1800       # V3 specification
  max_torque_nm: 2300       # V3 specification
  max_torque_rpm: 1100      # V3 specification
transmission:
  gear_ratios: [14.9, 11.7, 9.1, 7.1, 5.6, 4.4, 3.4, 2.6, 2.0, 1.6, 1.3, 1.0]   # V3 specification (12-speed AMT)
  final_drive: 2.85         # V3 specification
  type: automated_manual    # V3 specification: 12-speed automated manual gearbox; skip-shifts from the truck defaults
wheels:
  dynamic_radius_m: 0.49    # V3 specification (315/80 R22.5 class)
  driven_axle: rear         # 6x4: both tandem axles driven
body:
  curb_mass_kg: 7500        # V3 specification: tractor kerb mass (a 75 kg driver is added)
trailer:
  # VECTO Body_Trailers_Weights.csv: standard semitrailer ST1 curb mass 7500 kg.
  empty_mass_kg: 7500
  # 40 000 kg GCW (VECTO remark "GVM of tractor semitrailer combination = 40000kg", Directive 96/53/EC)
  # − 7575 kg tractor with driver − 7500 kg semitrailer = 24 925 kg: the loaded variant.
  payload_kg: 24925
  payload_max_kg: 24925
sources:
  weight_to_power_loaded_kg_per_kw: "40000 kg / 338 kW = 118 kg/kW (≈ the 120 kg/kW = 200 lb/hp HCM/AASHTO design truck)"
