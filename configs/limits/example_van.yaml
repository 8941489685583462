# An ILLUSTRATIVE spec sheet of a 3.5 t diesel van for the worked example of the README ("From a spec sheet
# to your vehicle in traffic"): round figures of the right order, not a real vehicle (no fully sourced van
# spec sheet was found, docs/validation.md "Fleet beyond V1-V3"; the same figures as the synthetic van of
# tests/dynamics/test_fleet.py). Everything not given is filled from the light_commercial defaults
# (dynamics/vehicle/defaults_heavy.py): body 6.836 m x 2.0 m, payload 1325 kg up to the 3.5 t gross mass.
name: example_van
category: light_commercial
engine: {fuel: diesel, max_power_kw: 103, max_power_rpm: 3500, max_torque_nm: 340, max_torque_rpm: 1600,
         max_torque_rpm_end: 2250, displacement_cc: 1968}
transmission: {type: manual, gear_ratios: [4.5, 2.4, 1.4, 1.0, 0.8, 0.65], final_drive: 3.9}
wheels: {dynamic_radius_m: 0.34, driven_axle: front}
body: {curb_mass_kg: 2100}
