# Botts' dots replaced by painted lane lines
category: repavement
description: "Botts' dots replaced by painted lane lines"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 400"
    - "clothoid 100 1200"
    - "arc 300 1200"
    - "clothoid 100 0"
    - "line 300"
    - "clothoid 100 -1500"
    - "arc 300 -1500"
    - "clothoid 100 0"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 16.0
  surface: concrete
  markings: botts_dots
  grade_amplitude: 0.015
  grade_wavelength_m: 1900.0
  superelevation: 0.02
  start_easting: 600750.0
  start_northing: 3457500.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.45
  terrain_relief: 3.5
  ditch_depth: 0.9
  guardrails: true
  pole_spacing_m: 0.0
  sign_spacing_m: 900.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 6.0
  truck_share: 0.3
changes:
  - kind: dots_to_paint
    start_m: 400.0
    end_m: 900.0
