"""Category defaults of the tractor-semitrailer (V3), every value with its public source.

Kept apart from the passenger-car :class:`dynamics.vehicle.defaults.CategoryDefaults` because a 6x4 tractor
with a 3-axle semitrailer needs per-axle geometry the car does not have. Sources are the ones
collected in docs/parameter_sources.md (§ numbers below refer to it):

* Chrono Kraz = Project Chrono, ``src/chrono_models/vehicle/kraz/*.cpp`` (R. Gericke, R. Serban), a
  6x4 tractor with a 3-axle semitrailer — masses, inertias, springs, dampers and geometry (§9-10);
* Chrono 315/80R22.5 = Project Chrono ``data/vehicle/citybus/tire/CityBus_Pac02Tire.tir``, "ADAMS/Car
  example for a typical truck tire (Pacejka Book)" (§1-2);
* Chrono sedan = ``data/vehicle/sedan/tire/Sedan_Pac02Tire.tir``, the car tyre of the same book (§1-2);
* VECTO = the EU heavy-duty CO2 tool, ``DeclarationData`` / ``Resources/Declaration`` (§6-8, §10).

Values marked ESTIMATE have no primary source that could be read; docs/validation.md says where the
predictions are sensitive to them.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from dynamics.vehicle.defaults import PASSENGER_CAR, CategoryDefaults


@dataclass(frozen=True)
class TruckDefaults:
    """Defaults filled in for everything a truck spec sheet does not give (SI units)."""

    driver_mass_kg: float
    # ---- tractor (6x4): axles measured rearward from the steer axle ----
    tractor_axle_x_m: tuple[float, float, float]
    tractor_tyres_per_axle: tuple[int, int, int]
    tractor_unsprung_axle_kg: tuple[float, float, float]
    tractor_spring_axle_npm: tuple[float, float, float]
    tractor_damper_axle_nspm: tuple[float, float, float]
    tractor_cog_from_front_axle_m: float
    tractor_cog_above_wheel_centre_m: float
    tractor_pitch_gyration_m: float
    fifth_wheel_from_front_axle_m: float
    fifth_wheel_above_wheel_centre_m: float
    # ---- semitrailer (3 axles): distances rearward from the kingpin ----
    trailer_empty_mass_kg: float
    trailer_axle_from_kingpin_m: tuple[float, float, float]
    trailer_tyres_per_axle: int
    trailer_unsprung_axle_kg: float
    trailer_spring_axle_npm: float
    trailer_damper_axle_nspm: float
    trailer_cog_from_kingpin_m: float
    trailer_cog_above_wheel_centre_m: float
    trailer_pitch_gyration_m: float
    payload_from_kingpin_m: float
    payload_height_m: float
    payload_pitch_radius_m: float
    trailer_length_m: float
    max_gross_combination_mass_kg: float
    # ---- tyres ----
    tyre_vertical_stiffness_npm: float
    tyre_damping_ratio: float
    tyre_nominal_load_n: float
    peak_load_sensitivity: float
    peak_scale: float
    slip_stiffness_scale: float
    relaxation_length_m: float
    rolling_resistance_coeff: float
    tractor_wheel_inertia_kgm2: float
    trailer_wheel_inertia_kgm2: float
    # ---- body / aerodynamics ----
    cd_a_m2: float
    width_m: float
    height_m: float
    length_m: float
    # ---- powertrain ----
    engine_displacement_l: float
    engine_inertia_kgm2: float
    engine_inertia_base_kgm2: float
    engine_inertia_per_litre_kgm2: float
    gearbox_input_inertia_kgm2: float
    efficiency_manual: float
    efficiency_automatic: float
    efficiency_automated_manual: float
    shift_time_manual_s: float
    shift_time_automatic_s: float
    shift_time_automated_manual_s: float
    clutch_engage_s: float
    min_time_in_gear_s: float
    reversal_delay_s: float
    road_speed_limit_kmh: float
    allow_skip_shift: bool
    idle_rpm_diesel: float
    rev_limit_per_power_rpm_diesel: float
    idle_torque_fraction_turbo: float
    power_at_rev_limit_fraction: float
    # ---- brake hooks (unused by the full-throttle speed-up) ----
    retarder_max_torque_nm: float
    engine_brake_torque_nm: float
    # ---- numerics ----
    baumgarte_omega_radps: float


# VECTO engine inertia (DeclarationData.Engine.EngineInertia): clutch 1.3 + base 0.41 + 0.27·V[l].
_DISPLACEMENT_L = 13.0
_VECTO_INERTIA_BASE_KGM2 = 1.3 + 0.41
_VECTO_INERTIA_PER_LITRE_KGM2 = 0.27

TRUCK_SEMITRAILER = TruckDefaults(
    # 75 kg driver: Regulation (EU) No 1230/2012, Art. 2(4)(a) ("mass in running order").
    driver_mass_kg=75.0,
    # Chrono Kraz (Kraz_tractor.cpp): axles at 0 / -4.08 / -5.48 m from the front axle.
    tractor_axle_x_m=(0.0, 4.08, 5.48),
    # Steer axle single tyres; drive axles twin tyres (Kraz_tractor.cpp twin spacing 0.335 m).
    tractor_tyres_per_axle=(2, 4, 4),
    # Chrono Kraz: front axle ≈ 756 kg (tube 581 + spindles + knuckles + links,
    # Kraz_tractor_FrontSuspension.cpp), drive axle ≈ 746 kg each (Kraz_tractor_RearSuspension.cpp),
    # plus per wheel tyre 90 kg (Kraz_tractor_Tire.cpp) + rim 30 kg (Kraz_tractor_Wheel.cpp).
    tractor_unsprung_axle_kg=(756.0 + 2 * 120.0, 746.0 + 4 * 120.0, 746.0 + 4 * 120.0),
    # Chrono Kraz: 592 176 N/m per side front, 1 026 439 N/m per side drive (two sides per axle).
    tractor_spring_axle_npm=(2 * 592_176.0, 2 * 1_026_439.0, 2 * 1_026_439.0),
    # Chrono Kraz: 94 248 / 163 363 N·s/m per side (low-speed slope of the degressive dampers).
    tractor_damper_axle_nspm=(2 * 94_248.0, 2 * 163_363.0, 2 * 163_363.0),
    # Chrono Kraz (Kraz_tractor_Chassis.cpp): chassis COM x = -2.0 m, z = +0.6 m above the wheel centres.
    tractor_cog_from_front_axle_m=2.0,
    tractor_cog_above_wheel_centre_m=0.6,
    # Chrono Kraz: Iyy = 28 485 kg·m² on 10 000 kg → radius of gyration 1.688 m (scaled with mass).
    tractor_pitch_gyration_m=math.sqrt(28_485.0 / 10_000.0),
    # Chrono Kraz: connector (fifth wheel) at x = -4.64 m, z = +0.82 m.
    fifth_wheel_from_front_axle_m=4.64,
    fifth_wheel_above_wheel_centre_m=0.82,
    # VECTO Body_Trailers_Weights.csv, standard semitrailer ST1: curb mass 7500 kg.
    trailer_empty_mass_kg=7500.0,
    # Chrono Kraz (Kraz_trailer.cpp): axles at -6.32 / -7.63 / -8.94 m from the kingpin.
    trailer_axle_from_kingpin_m=(6.32, 7.63, 8.94),
    # VECTO ST1-v2: 385/65 R22.5 single tyres on the semitrailer axles.
    trailer_tyres_per_axle=2,
    # Chrono Kraz_trailer_Suspension.cpp: 500 + 2×14.7 kg per axle, plus per wheel tyre 69.3 kg
    # (Kraz_trailer_Tire.cpp) and rim 30 kg (ESTIMATE: the Kraz tractor rim, Kraz_tractor_Wheel.cpp).
    trailer_unsprung_axle_kg=529.4 + 2 * (69.3 + 30.0),
    # Chrono Kraz_trailer_Suspension.cpp: 710 612 N/m and 113 097 N·s/m per side.
    trailer_spring_axle_npm=2 * 710_612.0,
    trailer_damper_axle_nspm=2 * 113_097.0,
    # Chrono Kraz (Kraz_trailer_Chassis.cpp): COM x = -6.0 m from the kingpin, z = +0.8 m.
    trailer_cog_from_kingpin_m=6.0,
    trailer_cog_above_wheel_centre_m=0.8,
    # Chrono Kraz: Iyy = 322 240 kg·m² on 20 000 kg → radius of gyration 4.014 m.
    trailer_pitch_gyration_m=math.sqrt(322_240.0 / 20_000.0),
    # The Kraz trailer COM (-6.0 m) is that of its loaded body; the payload is centred there too.
    payload_from_kingpin_m=6.0,
    # ESTIMATE: payload CG 1.9 m above ground (1.8-2.0 m, docs/parameter_sources.md §10, unsourced).
    payload_height_m=1.9,
    # Chrono Kraz trailer radius of gyration (loaded body), used for the payload's own inertia.
    payload_pitch_radius_m=math.sqrt(322_240.0 / 20_000.0),
    # CommonRoad parameters_vehicle4.py: trailer length 13.6 m.
    trailer_length_m=13.6,
    # VECTO Body_Trailers_Weights.csv remark "GVM of tractor semitrailer combination = 40000kg"
    # (Directive 96/53/EC).
    max_gross_combination_mass_kg=40_000.0,
    # Chrono 315/80R22.5: VERTICAL_STIFFNESS 1.0e6 N/m per tyre.
    tyre_vertical_stiffness_npm=1.0e6,
    # ESTIMATE: light tyre damping, ζ = 0.05 of the wheel-hop mode (as the car).
    tyre_damping_ratio=0.05,
    # Chrono 315/80R22.5: FNOMIN 35 000 N (LFZO 1) per tyre.
    tyre_nominal_load_n=35_000.0,
    # Chrono 315/80R22.5: PDX2 = -0.24431.
    peak_load_sensitivity=-0.24431,
    # Peak μ of the truck tyre relative to the car tyre on the same test surface: PDX1 0.77751
    # (Chrono 315/80R22.5) / 1.1739 (Chrono sedan); scales the surface preset D.
    peak_scale=0.77751 / 1.1739,
    # Slip stiffness B = PKX1/(PCX1·PDX1): truck 14.848/(1.7204·0.77751) = 11.10 against car
    # 22.303/(1.6411·1.1739) = 11.58 (same files); scales the surface preset B.
    slip_stiffness_scale=(14.848 / (1.7204 * 0.77751)) / (22.303 / (1.6411 * 1.1739)),
    # ESTIMATE: first-order relaxation length 0.6 m (docs/parameter_sources.md §1-2, unsourced).
    relaxation_length_m=0.6,
    # Chrono 315/80R22.5: QSY1 = 0.008 (rolling-resistance moment My = QSY1·R0·Fz, no speed terms).
    rolling_resistance_coeff=0.008,
    # VECTO Resources/Declaration/Wheels.csv: 315/80 R22.5 17.6 kg·m², 385/65 R22.5 19.2 kg·m² per wheel.
    tractor_wheel_inertia_kgm2=17.6,
    trailer_wheel_inertia_kgm2=19.2,
    # VECTO SegmentTable.csv CdxA_Default, group 10 (6x4 tractor): 8.8 m² (standard, non-certified).
    cd_a_m2=8.8,
    # Directive 96/53/EC Annex I maxima: width 2.55 m, height 4.0 m, length 16.5 m (also VECTO
    # SegmentTable height 4 and CommonRoad vehicle 4 l_total = 16.5 m).
    width_m=2.55,
    height_m=4.0,
    length_m=16.5,
    # ESTIMATE: 13 l heavy-duty diesel (the displacement enters only the VECTO inertia formula).
    engine_displacement_l=_DISPLACEMENT_L,
    # VECTO DeclarationData.Engine.EngineInertia: 1.3 + 0.41 + 0.27·V[l] kg·m² (used with the spec
    # sheet's engine.displacement_cc; without it, at the 13 l estimate).
    engine_inertia_base_kgm2=_VECTO_INERTIA_BASE_KGM2,
    engine_inertia_per_litre_kgm2=_VECTO_INERTIA_PER_LITRE_KGM2,
    engine_inertia_kgm2=_VECTO_INERTIA_BASE_KGM2 + _VECTO_INERTIA_PER_LITRE_KGM2 * _DISPLACEMENT_L,
    # VECTO DeclarationData.Gearbox.Inertia = 0 (folded into engine / clutch).
    gearbox_input_inertia_kgm2=0.0,
    # VECTO generic constant loss-map efficiencies 0.96 (gearbox) × 0.96 (axle).
    efficiency_manual=0.96 * 0.96,
    # ESTIMATE: automatic with torque converter, same as the car category.
    efficiency_automatic=0.88,
    efficiency_automated_manual=0.96 * 0.96,
    # VECTO GearboxType.TractionInterruption(): MT 2 s, AT 0 s (current APT), AMT 1 s.
    shift_time_manual_s=2.0,
    shift_time_automatic_s=0.0,
    shift_time_automated_manual_s=1.0,
    # ESTIMATE: clutch launch engagement 2.0 s (1.5-2.5 s, docs/parameter_sources.md §7-8, unsourced).
    clutch_engage_s=2.0,
    # VECTO DeclarationData.Gearbox.MinTimeBetweenGearshifts = 1.5 s (current versions).
    min_time_in_gear_s=1.5,
    # VECTO DeclarationData.Gearbox: downshift-after-upshift and upshift-after-downshift delays, 10 s
    # each (docs/parameter_sources.md §7-8). Without it a loaded V3 on a 5 % upgrade hunts 5 ⇄ 6.
    reversal_delay_s=10.0,
    # Road-speed limiter of heavy goods vehicles (N3): 90 km/h, Council Directive 92/6/EEC as
    # amended by Directive 2002/85/EC, Art. 3.
    road_speed_limit_kmh=90.0,
    # Skip-shifting allowed: the shared shift strategy picks the gear of highest quasi-static
    # acceleration, not only the next one (docs/model.md, "Powertrain, shifts and hooks").
    allow_skip_shift=True,
    # ESTIMATE: heavy-duty diesel idle 600 rpm (docs/parameter_sources.md §11, unsourced).
    idle_rpm_diesel=600.0,
    # Chrono Kraz engine map: cut-off 2400-2500 rpm against ≈2200 rpm rated → 1.1 × rated speed.
    rev_limit_per_power_rpm_diesel=1.1,
    # Chrono Kraz engine map: 400 of 733 N·m at 500 rpm → 0.55 of the peak torque near idle.
    idle_torque_fraction_turbo=0.55,
    # ESTIMATE: power at the rev limit 0.9 × rated (as the car category).
    power_at_rev_limit_fraction=0.9,
    # Hooks, off by default: no retarder, no engine brake in the full-throttle speed-up.
    retarder_max_torque_nm=0.0,
    engine_brake_torque_nm=0.0,
    # Numerical choice, not physics: critically damped Baumgarte stabilization, ω_B = 10 rad/s
    # (well below the 5 ms RK4 step's stability limit, above the 1-2 Hz body modes' drift rates).
    baumgarte_omega_radps=10.0,
)


def powertrain_view(d: TruckDefaults = TRUCK_SEMITRAILER) -> CategoryDefaults:
    """The truck's powertrain defaults in the car's :class:`CategoryDefaults` shape, so that the
    shared spec-sheet engine and gearbox builders serve both categories. Only the powertrain fields
    of the returned object are truck values; its car-geometry fields are never read for a truck."""
    return dataclasses.replace(
        PASSENGER_CAR,
        engine_inertia_kgm2=d.engine_inertia_kgm2,
        engine_inertia_base_kgm2=d.engine_inertia_base_kgm2,
        engine_inertia_per_litre_kgm2=d.engine_inertia_per_litre_kgm2,
        # VECTO's formula is for diesel engines already: no CI factor on top
        engine_inertia_diesel_factor=1.0,
        gearbox_input_inertia_kgm2=d.gearbox_input_inertia_kgm2,
        efficiency_manual=d.efficiency_manual,
        efficiency_automatic=d.efficiency_automatic,
        efficiency_automated_manual=d.efficiency_automated_manual,
        shift_time_manual_s=d.shift_time_manual_s,
        shift_time_automatic_s=d.shift_time_automatic_s,
        shift_time_automated_manual_s=d.shift_time_automated_manual_s,
        clutch_engage_s=d.clutch_engage_s,
        min_time_in_gear_s=d.min_time_in_gear_s,
        reversal_delay_s=d.reversal_delay_s,
        allow_skip_shift=d.allow_skip_shift,
        idle_rpm_diesel=d.idle_rpm_diesel,
        rev_limit_per_power_rpm_diesel=d.rev_limit_per_power_rpm_diesel,
        idle_torque_fraction_turbo=d.idle_torque_fraction_turbo,
        power_at_rev_limit_fraction=d.power_at_rev_limit_fraction,
    )
