# roadside grass mown by 0.5 m (both side)
category: terrain
description: "roadside grass mown by 0.5 m (both side)"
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
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 20.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.005
  grade_wavelength_m: 1900.0
  superelevation: 0.03
  start_easting: 632750.0
  start_northing: 3447240.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.72
  terrain_relief: 1.5
  ditch_depth: 0.9
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 6.0
  truck_share: 0.4
changes:
  - kind: mow_grass
    start_m: 340.0
    end_m: 890.0
    mow_height_m: 0.5
    side: both
