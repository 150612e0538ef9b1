# lane markings repainted with a shift
category: repavement
description: "lane markings repainted with a shift"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 3400"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: barrier
  median_width: 4.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.025
  grade_wavelength_m: 1300.0
  superelevation: 0.03
  start_easting: 608250.0
  start_northing: 3464740.0
  start_heading_deg: 0.0
roadside:
  grass_height: 0.35
  terrain_relief: 5.5
  ditch_depth: 0.7
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 4.0
  truck_share: 0.4
changes:
  - kind: shift_markings
    start_m: 350.0
    end_m: 900.0
    lateral_shift_m: 0.3
    longitudinal_shift_m: 4.5
