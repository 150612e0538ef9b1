# roadside grass mown by 0.4 m (right side)
category: terrain
description: "roadside grass mown by 0.4 m (right side)"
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
  median_width: 12.0
  surface: asphalt
  markings: worn_paint
  grade_amplitude: 0.02
  grade_wavelength_m: 1600.0
  superelevation: 0.03
  start_easting: 608500.0
  start_northing: 3457740.0
  start_heading_deg: 15.0
roadside:
  grass_height: 0.6
  terrain_relief: 4.5
  ditch_depth: 0.8
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 5.0
  truck_share: 0.4
changes:
  - kind: mow_grass
    start_m: 460.0
    end_m: 900.0
    mow_height_m: 0.4
    side: right
