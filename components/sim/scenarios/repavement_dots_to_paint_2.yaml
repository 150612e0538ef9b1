# Botts' dots replaced by painted lane lines
category: repavement
description: "Botts' dots replaced by painted lane lines"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 1500"
    - "clothoid 200 4000"
    - "arc 600 4000"
    - "clothoid 200 0"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 24.0
  surface: asphalt
  markings: botts_dots
  grade_amplitude: 0.01
  grade_wavelength_m: 1600.0
  superelevation: 0.03
  start_easting: 632500.0
  start_northing: 3454240.0
  start_heading_deg: 140.0
roadside:
  grass_height: 0.4
  terrain_relief: 2.5
  ditch_depth: 0.8
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 5.0
  truck_share: 0.4
changes:
  - kind: dots_to_paint
    start_m: 350.0
    end_m: 900.0
