# typical interstate 13: long homogeneous stretches
category: highway
description: "typical interstate 13: long homogeneous stretches"
length_m: 3400.0
speed_kph: 100.0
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
  grade_amplitude: 0.01
  grade_wavelength_m: 1300.0
  superelevation: 0.02
  start_easting: 612250.0
  start_northing: 3475000.0
  start_heading_deg: 15.0
roadside:
  grass_height: 0.35
  terrain_relief: 2.5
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
