# trucks beside the ego: mapping on the right, test on the left
category: occlusion
description: "trucks beside the ego: mapping on the right, test on the left"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 700"
    - "clothoid 150 -3000"
    - "arc 700 -3000"
    - "clothoid 150 0"
    - "line 400"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 16.0
  surface: asphalt
  markings: worn_paint
  grade_amplitude: 0.01
  grade_wavelength_m: 1600.0
  superelevation: 0.025
  start_easting: 604500.0
  start_northing: 3447120.0
  start_heading_deg: 140.0
roadside:
  grass_height: 0.4
  terrain_relief: 2.5
  ditch_depth: 0.8
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 6.0
  truck_share: 0.35
changes:
  - kind: occlusion
    start_m: 450.0
    end_m: 830.0
    side: left
mapping_changes:
  - kind: occlusion
    start_m: 450.0
    end_m: 830.0
    side: right
