# V2: compact passenger car, turbocharged diesel (CI) engine, 5-speed manual gearbox.
# A real car: cars-data.com record of a 2013 segment-A 3-door hatchback, 1248 cc turbo diesel,
# as scraped in the EU Joint Research Centre repository JRCSTU/co2mpas_driver,
# file co2mpas_driver/db/EuroSegmentCar_cleaned.csv @ 8f3f6102c491770e92ae6708a4e702e07ed359b0,
# row Category-Item 39393. Every figure below is from that row unless a comment says otherwise;
# all other parameters come from the passenger_car category defaults (dynamics/vehicle/defaults.py).
name: v2_pc_ci
category: passenger_car
engine:
  fuel: diesel            # Drive-Fuel
  max_power_kw: 70        # Fuel Engine-Max power
  max_power_rpm: 4000     # Fuel Engine-Max power RPM
  max_torque_nm: 200      # Fuel Engine-Max torque
  max_torque_rpm: 1500    # Fuel Engine-Max torque RPM
  displacement_cc: 1248   # Fuel Engine-Capacity (sets the engine inertia, dynamics/vehicle/defaults.py)
transmission:
  gear_ratios: [3.91, 2.16, 1.35, 0.97, 0.77]   # Transmission / Gear ratio-Gear Box Ratios
  final_drive: 3.44                             # Transmission / Gear ratio-Final drive
  type: manual                                  # General Specifications-Transmission
wheels:
  dynamic_radius_m: 0.28374   # Chassis-Rolling Radius Dynamic, 283.74 mm (JRC-derived column)
  driven_axle: front          # Drive-Wheel drive
body:
  curb_mass_kg: 955           # Weights-Empty mass (without driver: JRC treats it as DIN kerb mass)
  mass_convention: din
  wheelbase_m: 2.3            # Exterior sizes-Wheelbase
  width_m: 1.627              # Exterior sizes-Width
  height_m: 1.488             # Exterior sizes-Height
  length_m: 3.546             # Exterior sizes-Length
  payload_max_kg: 390         # Weights-Max. permissible mass 1420 kg − 955 kg − 75 kg driver
sources:
  published_0_100_s: "11.0 (Performance-Acceleration 0-100 km/h, same row)"
  published_v_max_kmh: "180 (Performance-Top speed, same row)"
