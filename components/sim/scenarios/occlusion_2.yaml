# trucks beside the ego: mapping on the right, test on both sides
category: occlusion
description: "trucks beside the ego: mapping on the right, test on both sides"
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
  surface: concrete
  markings: worn_paint
  grade_amplitude: 0.015
  grade_wavelength_m: 1600.0
  superelevation: 0.02
  start_easting: 624500.0
  start_northing: 3471500.0
  start_heading_deg: -110.0
roadside:
  grass_height: 0.4
  terrain_relief: 3.5
  ditch_depth: 0.8
  guardrails: true
  pole_spacing_m: 0.0
  sign_spacing_m: 900.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 6.0
  truck_share: 0.3
changes:
  - kind: occlusion
    start_m: 330.0
    end_m: 670.0
    side: both
mapping_changes:
  - kind: occlusion
    start_m: 330.0
    end_m: 670.0
    side: right
