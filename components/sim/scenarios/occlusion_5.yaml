# trucks beside the ego: mapping on the left, test on the right
category: occlusion
description: "trucks beside the ego: mapping on the left, test on the right"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 3400"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: barrier
  median_width: 4.0
  surface: asphalt
  markings: botts_dots
  grade_amplitude: 0.005
  grade_wavelength_m: 1300.0
  superelevation: 0.02
  start_easting: 600250.0
  start_northing: 3443500.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.35
  terrain_relief: 1.5
  ditch_depth: 0.7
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
  - kind: occlusion
    start_m: 420.0
    end_m: 760.0
    side: right
mapping_changes:
  - kind: occlusion
    start_m: 420.0
    end_m: 760.0
    side: left
