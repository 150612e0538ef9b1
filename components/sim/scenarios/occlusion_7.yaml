# trucks beside the ego: mapping on the left, test on the right
category: occlusion
description: "trucks beside the ego: mapping on the left, test on the right"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 500"
    - "clothoid 80 900"
    - "arc 250 900"
    - "clothoid 80 0"
    - "line 800"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 16.0
  surface: concrete
  markings: paint
  grade_amplitude: 0.015
  grade_wavelength_m: 1900.0
  superelevation: 0.03
  start_easting: 608750.0
  start_northing: 3450740.0
  start_heading_deg: -20.0
roadside:
  grass_height: 0.45
  terrain_relief: 3.5
  ditch_depth: 0.9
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
  vehicles_per_km: 6.0
  truck_share: 0.4
changes:
  - kind: occlusion
    start_m: 480.0
    end_m: 780.0
    side: right
mapping_changes:
  - kind: occlusion
    start_m: 480.0
    end_m: 780.0
    side: left
