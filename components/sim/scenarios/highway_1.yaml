# typical interstate 1: long homogeneous stretches
category: highway
description: "typical interstate 1: long homogeneous stretches"
length_m: 3400.0
speed_kph: 100.0
road:
  segments:
    - "line 900"
    - "clothoid 120 -1800"
    - "arc 400 -1800"
    - "clothoid 120 0"
    - "line 500"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: barrier
  median_width: 4.0
  surface: asphalt
  markings: botts_dots
  grade_amplitude: 0.025
  grade_wavelength_m: 1300.0
  superelevation: 0.02
  start_easting: 600250.0
  start_northing: 3471500.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.35
  terrain_relief: 5.5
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
  vehicles_per_km: 4.0
  truck_share: 0.3
