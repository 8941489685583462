# V1: compact passenger car, turbocharged petrol (SI) engine, 5-speed manual gearbox.
# A real car: cars-data.com record of a 2012 segment-B 3-door hatchback, 1149 cc turbo petrol,
# as scraped in the EU Joint Research Centre repository JRCSTU/co2mpas_driver,
# file co2mpas_driver/db/EuroSegmentCar_cleaned.csv @ 8f3f6102c491770e92ae6708a4e702e07ed359b0,
# row Category-Item 40516. Every figure below is from that row unless a comment says otherwise;
# all other parameters come from the passenger_car category defaults (dynamics/vehicle/defaults.py).
name: v1_pc_si
category: passenger_car
engine:
  fuel: petrol            # Drive-Fuel
  max_power_kw: 74        # Fuel Engine-Max power
  max_power_rpm: 5500     # Fuel Engine-Max power RPM
  max_torque_nm: 145      # Fuel Engine-Max torque
  max_torque_rpm: 3000    # Fuel Engine-Max torque RPM
  displacement_cc: 1149   # Fuel Engine-Capacity (sets the engine inertia, dynamics/vehicle/defaults.py)
transmission:
  gear_ratios: [3.73, 2.05, 1.39, 1.03, 0.82]   # Transmission / Gear ratio-Gear Box Ratios
  final_drive: 3.88                             # Transmission / Gear ratio-Final drive
  type: manual                                  # General Specifications-Transmission
wheels:
  dynamic_radius_m: 0.29194   # Chassis-Rolling Radius Dynamic, 291.94 mm (JRC-derived column)
  driven_axle: front          # Drive-Wheel drive
body:
  curb_mass_kg: 1065          # Weights-Empty mass (without driver: JRC treats it as DIN kerb mass)
  mass_convention: din
  wheelbase_m: 2.575          # Exterior sizes-Wheelbase
  width_m: 1.707              # Exterior sizes-Width
  height_m: 1.493             # Exterior sizes-Height
  length_m: 4.027             # Exterior sizes-Length
  payload_max_kg: 440         # Weights-Max. permissible mass 1580 kg − 1065 kg − 75 kg driver
sources:
  published_0_100_s: "11.0 (Performance-Acceleration 0-100 km/h, same row)"
  published_v_max_kmh: "184 (Performance-Top speed, same row)"
