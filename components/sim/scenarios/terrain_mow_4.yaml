# roadside grass mown by 1.0 m (both side)
category: terrain
description: "roadside grass mown by 1.0 m (both side)"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 3400"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: barrier
  median_width: 4.0
  surface: concrete
  markings: botts_dots
  grade_amplitude: 0.015
  grade_wavelength_m: 1300.0
  superelevation: 0.025
  start_easting: 604250.0
  start_northing: 3454120.0
  start_heading_deg: 170.0
roadside:
  grass_height: 1.35
  terrain_relief: 3.5
  ditch_depth: 0.7
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 4.0
  truck_share: 0.35
changes:
  - kind: mow_grass
    start_m: 420.0
    end_m: 900.0
    mow_height_m: 1.0
    side: both
