# Traffic-mix presets: the share of each vehicle category in traffic (vehicle-kilometres), from published
# traffic statistics. Read by dynamics.traffic_mix.load_traffic_mix_presets() (package data: it ships in the
# wheel); the format is in that module's docstring. Every number carries its source. The environments take a
# preset by name: config traffic_mix "norway_all_roads" (envs.categories.parse_traffic_mix). Categories:
# V1 petrol car, V2 diesel car, V3 articulated HGV (tractor-semitrailer), N1 van (goods vehicle <= 3.5 t),
# N3 two-axle rigid lorry (N2/N3), M3 bus/coach.
#
# Only a national, all-roads mix could be sourced in this session (2026-12-15): the by-road-class tables
# (UK DfT TRA0104, BASt counting stations) are spreadsheets whose numbers were not readable through the
# session's search tool, so no "urban", "rural" or "motorway" preset is given (docs/validation.md,
# "Fleet beyond V1-V3").
presets:
  norway_all_roads:
    description: >-
      Norway, all public roads, road traffic volumes by vehicle type (million vehicle-km), Statistics
      Norway (SSB) table published 2012-05-04 (the table id in its address); the table's first column
      (all vehicle ages).
    quantity: vehicle_km
    unit: million vehicle-km
    vehicle_km:
      cars:
        value: 32801.3
        source: >-
          SSB https://www.ssb.no/a/english/kortnavn/klreg_en/tab-2012-05-04-03-en.html: "Passenger cars"
          32 252.8 + "Taxis" 548.5 (ambulances 37.6 and motor homes 193.1 of "All passenger cars" left out)
      N1:
        value: 7382.2
        source: >-
          same table: "All vans and small lorries" 7 382.2 (small and large vans, small and large combined
          vehicles, small lorries: the goods vehicles of at most 3.5 t)
      N3:
        value: 1317.9
        source: >-
          same table: "Lorries with gross vehicle weight of 12 tonnes or less" 55.9 + "over 12 tonnes"
          1 262.0 (rigid lorries, with or without a drawbar trailer)
      V3:
        value: 560.4
        source: same table, "Road tractors" 560.4 (tractor-semitrailer combinations)
      M3:
        value: 513.2
        source: same table, "Buses and coaches" 513.2 (mini-buses 97.7, category M2, left out)
    car_split:
      diesel_share:
        value: 0.39
        source: >-
          NOT NORWAY: the nearest sourced split, Great Britain. "Diesel cars accounted for 39% of all
          licensed cars at the end of 2018" (DfT Vehicle Licensing Statistics 2018 as reported by Fleet
          World, https://fleetworld.co.uk/number-of-licensed-vehicles-rises-despite-declining-registrations/).
          No Norwegian petrol/diesel split of the car fleet was found; V1 takes the petrol and alternative-fuel
          remainder.
