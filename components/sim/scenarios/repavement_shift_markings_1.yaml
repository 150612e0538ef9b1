# lane markings repainted with a shift
category: repavement
description: "lane markings repainted with a shift"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 2000"
    - "arc 800 6000"
    - "line 600"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 20.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.02
  grade_wavelength_m: 1000.0
  superelevation: 0.025
  start_easting: 604000.0
  start_northing: 3461120.0
  start_heading_deg: 170.0
roadside:
  grass_height: 0.3
  terrain_relief: 4.5
  ditch_depth: 0.6
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 2200.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 3.0
  truck_share: 0.35
changes:
  - kind: shift_markings
    start_m: 300.0
    end_m: 800.0
    lateral_shift_m: 0.5
    longitudinal_shift_m: 0.0
