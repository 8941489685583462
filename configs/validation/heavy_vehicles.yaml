# Published heavy-vehicle (tractor-semitrailer) performance data for maxaccel validation.
# Every figure below was seen in a search result at the cited URL. Unit conversions are
# exact (1 mph = 1.609344 km/h, 1 lb = 0.45359237 kg) and shown next to the original units.
#
# STATUS: the US Highway Capacity Manual, 7th edition (TRB 2022), was read
# in a public markdown transcription of its chapters 12, 25 and 26 (GitHub
# crosstraffic/transportations-library, files chap12.md / chap25.md / chap26.md at commit
# 4a77c4d64a8207b9b0352b70a02451ad716b1473), together with the same repository's digitisation of
# HCM Exhibit 25-21 (src/hcm/common/truck_curves.rs at commit 0360cf96508608b6d197bb2ca2906055d50628ea,
# values measured off the exhibit raster; its calibration tests reproduce the manual's own reads
# within 1 s/mi). Those give crawl speeds of the HCM tractor-trailer (TT), whose weight-to-power
# ratio is 150 lb/hp: "the TT population has a median weight-to-horsepower ratio of 150 lb/hp"
# (chap12.md) and "Curves in this graph assume a weight-to-horsepower ratio of 150" (the TT
# exhibits of chap26.md). CAVEAT: the transcription's note under Exhibit 25-21 itself says "100";
# at 100 lb/hp (61 kg/kW) the V3 force balance (limiter removed) holds 97.6 km/h on 3 %, far
# above the exhibit's 79 km/h, so the 150 of chapters 12 and 26 is taken (docs/validation.md).
# The AASHTO Green Book, Rakha et al. (2001) and the FHWA / UMTRI reports could still not be read;
# they stay under `references_without_values`.
# No manufacturer gradeability / startability figure for a 40 t combination was found.

crawl_speeds:
  # HCM 7th ed. (TRB 2022), Exhibit 25-21 (TT spot rates vs distance), 150 lb/hp = 91.24 kg/kW
  # (1 lb = 0.45359237 kg, 1 hp = 0.745699872 kW). The HCM curves "are based on a model that
  # assumes constant peak-engine power" (chap25.md). Compared with the sustained crawl speed.
  - grade_pct: 3
    weight_to_power_kg_per_kw: 91.24
    original: "73 s/mi (49.3 mi/h)"
    crawl_speed_kmh: 79.3          # 49.3 mi/h × 1.609344
    reading: text
    source: "HCM 7th ed. (TRB 2022) ch. 25, freeway example problem, composite grade: 'TTs approach their crawl speed at 10,000 ft, namely 73 s/mi (49.3 mi/h)' (Exhibit 25-21); transcription crosstraffic/transportations-library chap25.md @ 4a77c4d64a8207b9b0352b70a02451ad716b1473"
  - grade_pct: 2
    weight_to_power_kg_per_kw: 91.24
    original: "57.1 mi/h (63 s/mi)"
    crawl_speed_kmh: 91.9          # 57.1 mi/h × 1.609344
    reading: text
    source: "HCM 7th ed. (TRB 2022) ch. 25 example problem: 'Exhibit 25-21 shows TTs reach their crawl speed of 57.1 mi/h (63 s/mi) on a 2% grade'; chap25.md @ 4a77c4d64a8207b9b0352b70a02451ad716b1473"
    note: "Above the EU N3 road-speed limiter (90 km/h) that V3 carries: the model's value is the limiter, so this entry checks little beyond it."
  - grade_pct: 5
    weight_to_power_kg_per_kw: 91.24
    original: "106.6 s/mi (33.8 mi/h), both branches of the 5 % curve at 10,000 ft"
    crawl_speed_kmh: 54.3          # 3600 / 106.6 mi/h × 1.609344
    reading: digitised
    source: "HCM 7th ed. Exhibit 25-21, TT 5 % curves as digitised in crosstraffic/transportations-library src/hcm/common/truck_curves.rs @ 0360cf96508608b6d197bb2ca2906055d50628ea: decelerating branch 106.45 s/mi and accelerating branch 106.57 s/mi at 10,000 ft (both branches meet: the crawl rate). The manual's text gives one read on this curve, 'approximately 103 s/mi (35.0 mi/h)' at 7,330 ft while still decelerating, i.e. an upper bound of 56.3 km/h."
  # Manufacturer claims; the comparator's weight-to-power ratio is not stated (expected failures).
  - grade_pct: 5
    weight_to_power_kg_per_kw: null
    original: "loaded to 80,000 lb (36,287 kg) GCW; power not stated"
    crawl_speed_kmh: 72.4          # 45 mph
    source: "Tesla Semi unveiling claim (Nov 2017), as reported at http://www.motorward.com/2017/11/tesla-semi-truck-unveiled-with-5-second-0-to-60-time/ and https://haymakertavern.com/web-stories/how-fast-is-the-new-tesla-semi-truck/"
    note: "Tesla's statement that 'a regular diesel truck' climbs a 5% grade at 45 mph fully loaded. Marketing comparison, not a measured or standard curve; whether 45 mph is the true crawl (steady-state) speed is not stated. Low confidence."
  - grade_pct: 5
    weight_to_power_kg_per_kw: null
    original: "80,000 lb (36,287 kg) GCW, battery-electric tractor; power not stated in the sources seen"
    crawl_speed_kmh: 104.6         # 65 mph
    source: "Tesla Semi claim: http://www.christiantransfers.eu/blog/the-tesla-semi-electric-truck-exceeds-the-hype/ ; http://www.motorward.com/2017/11/tesla-semi-truck-unveiled-with-5-second-0-to-60-time/"
    note: "'Can maintain 65 mph fully laden up a 5 percent grade.' Electric truck, manufacturer claim - not representative of a diesel 40 t combination; kept for completeness only."

gradeability: []
  # Still nothing quantitative for a 40 t combination. Second-hand only
  # (another project's notes on GitHub, primary text not read, so NOT used as a comparator):
  # Regulation (EU) No 1230/2012, Annex I part C (N2/N3): towing vehicles "shall be capable of
  # starting five times within five minutes at an up-hill gradient of at least 12%" at the
  # combination's maximum laden mass. V3's simulated startability at 40 t is 22.6 %.
  # Nothing quantitative found. Note for follow-up: EU Regulation (EU) No 1230/2012 / UNECE
  # startability requirements and OEM spec sheets (Volvo FH, Scania R, Actros, DAF XF, MAN TGX)
  # were searched for, but no stored page opening contained a startability % for 40 t.

acceleration:
  - speed_from_kmh: 56.3           # 35 mi/h
    speed_to_kmh: 80.5             # 50 mi/h
    distance_m: 358.6              # 1176.6 ft
    grade_pct: 0
    weight_to_power_kg_per_kw: 91.24
    reading: digitised
    vehicle: "HCM 7th ed. tractor-trailer (150 lb/hp), constant peak-engine power model (no gear shifts)"
    source: "HCM Exhibit 25-21, TT 0 % accelerating branch (enters at 20 mi/h), digitised in crosstraffic/transportations-library src/hcm/common/truck_curves.rs @ 0360cf96508608b6d197bb2ca2906055d50628ea; 102.86 s/mi (35 mi/h) at 453 ft and 72.0 s/mi (50 mi/h) at 1630 ft, linear interpolation between the 250 ft stations"
    note: "Distance, not time, because the exhibit is spot rate against distance. HCM ch. 25: models that 'account for gear shifting ... can produce longer travel times'. Reported, no target."
  - speed_from_kmh: 0
    speed_to_kmh: 96.6             # 60 mph
    time_s: 20
    mass_kg: 36287                 # 80,000 lb GCW, "fully loaded"
    engine_power_kw: null
    vehicle: "Tesla Semi (battery-electric tractor-semitrailer)"
    source: "Tesla claim quoted at http://www.christiantransfers.eu/blog/the-tesla-semi-electric-truck-exceeds-the-hype/ , https://www.slashgear.com/1151365/how-much-weight-can-a-tesla-semi-carry-compared-to-a-diesel-semi/ and https://newssateek.com/watch-tesla-semi-blow-past-diesel-trucks-up-a-hill/ (quotes Tesla site: 'Accelerate from 0-60 mph in 20 seconds, fully loaded')"
    note: "Manufacturer claim for an electric truck; motor power not given in the sources seen. Same sources give 0-60 mph in 5 s for the tractor without trailer. Not a diesel benchmark."
  - speed_from_kmh: 0
    speed_to_kmh: 96.6             # 60 mph
    time_s: 60                     # "about a minute"
    mass_kg: 36287                 # 80,000 lb
    engine_power_kw: null
    vehicle: "'a diesel truck' with a full 80,000-pound load (power not stated)"
    source: "Tesla Semi press release, 17 Nov 2017, as copied on seminar29.ru (search corpus): 'It does 0-60 mph in 20 seconds with a full 80,000-pound load, a task that takes a diesel truck about a minute.'"
    note: "Marketing comparison; power unknown. Model: V3 (338 kW) at 36,287 kg without the EU limiter (US trucks are governed near 65-70 mph): 79.4 s (+32 %), docs/validation.md. Reported only."
  - speed_from_kmh: 0
    speed_to_kmh: 96.6             # 60 mph
    time_s_min: 30
    mass_kg: null
    engine_power_kw: null
    vehicle: "generic diesel semi-truck, load unspecified"
    source: "https://newssateek.com/watch-tesla-semi-blow-past-diesel-trucks-up-a-hill/"
    note: "Journalistic statement 'depending on the load ... can sometimes take over 30 seconds to get to 60 mph'. Lower bound only, unattributed, low confidence."

reference_tractor:
  # Partial: no gear ratios, axle ratio, tyre size or tare masses were visible in the sources.
  model: "Volvo FH 440 6x4 truck tractor (South African road test)"
  source: "https://archives.focusontransport.co.za/a-pleasure-for-driver-and-passenger/"
  engine: {fuel: diesel, type: "Volvo D13, 6-cyl turbo-intercooled", max_power_kw: 324, max_power_hp: 440, max_torque_nm: 2200}
  transmission: {type: amt, gears: 12, name: "Volvo I-Shift (automated splitter/range-change)"}
  test_gross_combination_mass_kg: 53740
  note: >
    Tested coupled to interlink trailers at 53,740 kg GCM (not 40 t). The article says 80 km/h
    in top gear falls in the middle of the maximum-torque band. Torque rpm, gear ratios, axle
    ratio, tyre size, tractor kerb mass and trailer tare were not given in the visible text.
  other_seen:
    - {model: "Volvo FH16 (2004) D16 610 hp", max_power_hp: 610, max_torque_nm: 2800, max_torque_rpm: 900, max_torque_rpm_end: 1500, source: "http://thefh16project.com/original/original_eng.html"}

references_without_values:
  - "Rakha H., Lucic I., Demarchi S.H., Setti J.R., Van Aerde M. (2001) Vehicle Dynamics Model for Predicting Maximum Truck Acceleration Levels, J. Transp. Eng. 127(5):418 - https://ro.scribd.com/document/378786417/Vehicle-Dynamics-Model-for-Predicting-Maximum-Truc"
  - "Rakha H., Yu B. Truck performance curves reflective of truck and pavement characteristics (TRUCKSIM reproduces HCM curves for a 120 kg/kW = 200 lb/hp truck) - https://tr.scribd.com/document/252269912/Pavement-Impacts-on-Trucks-Ver2-0"
  - "Updated Commercial Truck Speed Versus Distance-Grade Curves for the Highway Capacity Manual, TRR 2483 (2015), doi:10.3141/2483-11 - https://scholarcommons.usf.edu/cutr_facpub/6/"
  - "Gillespie T.D. (1986/87) Methods for Predicting Truck Speed Loss on Grades, FHWA / UMTRI-85-39 - https://rosap.ntl.bts.gov/view/dot/88534"
  - "Fancher P.S. (1983) Vehicle Acceleration Characteristics Influencing Highway Design, NCHRP interim report UMTRI-83-21 - https://www.scribd.com/document/646197337/Vehicle-Accelerkion-Characteristics"
  - "Stopper, Darnell, Voeglie (2010) Determining a 'best effort' heavy truck acceleration rate based on time, weight and distance (167 runs, 7 weight classes) - https://www.safetylit.org/unapi/conversion.php?export=bib&id=ct%2Acitjournalarticle_384525_38"
  - "SAE 2012-01-0597 Low Speed Acceleration of Tractor-Semitrailers Equipped with Automated Transmissions (Volvo VNL, Freightliner Cascadia, loaded/empty) - http://www.hcei.ca/news/?p=9"
  - "Danaher, McDonough, Donaldson (SAE WCX 2019) Two Phase Heavy Truck Acceleration Model (review of 268 tests) - https://kineticorp.com/two-phase-heavy-truck-acceleration-model/"
  - "Australian NTC Performance-Based Standards Scheme - The Standards and Vehicle Assessment Rules (startability, gradeability, acceleration capability levels) - https://1library.net/document/qmv2p49q-performance-based-standards-scheme-standards-vehicle-assessment-rules.html"
  # further sources found, numeric content again not readable
  - "Harwood D.W. et al. (2003) Review of Truck Characteristics as Factors in Roadway Design, NCHRP Report 505 (Appendix D: field estimates of truck weight-to-power ratios; Appendix E: truck speed profile model) - https://nap.nationalacademies.org/read/23379/chapter/15"
  - "Yu B. (2005) Modeling Truck Motion along Grade Sections, PhD dissertation, Virginia Tech (TRUCKSIM, AASHTO/HCM curves) - https://documents.pub/document/modeling-truck-motion-along-grade-sections-2-vehicle-dynamics-model-111-3.html"
  - "TxDOT Roadway Design Manual 4.8.1: AASHTO critical lengths of grade for a 200-lb/hp truck, entering speed 70 mph (figure only) - https://www.txdot.gov/manuals/des/rdw/chapter-4--basic-design-criteria/4-8-vertical-alignment/4-8-1-grades.html"
