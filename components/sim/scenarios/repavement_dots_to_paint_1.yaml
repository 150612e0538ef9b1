# Botts' dots replaced by painted lane lines
category: repavement
description: "Botts' dots replaced by painted lane lines"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 900"
    - "clothoid 120 -1800"
    - "arc 400 -1800"
    - "clothoid 120 0"
    - "line 500"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: barrier
  median_width: 4.0
  surface: asphalt
  markings: botts_dots
  grade_amplitude: 0.005
  grade_wavelength_m: 1300.0
  superelevation: 0.025
  start_easting: 628250.0
  start_northing: 3450620.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.35
  terrain_relief: 1.5
  ditch_depth: 0.7
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 4.0
  truck_share: 0.35
changes:
  - kind: dots_to_paint
    start_m: 300.0
    end_m: 800.0
