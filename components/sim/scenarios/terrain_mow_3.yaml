# roadside grass mown by 0.7 m (left side)
category: terrain
description: "roadside grass mown by 0.7 m (left side)"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 2000"
    - "arc 800 6000"
    - "line 600"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 20.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.01
  grade_wavelength_m: 1000.0
  superelevation: 0.02
  start_easting: 600000.0
  start_northing: 3450500.0
  start_heading_deg: -20.0
roadside:
  grass_height: 0.97
  terrain_relief: 2.5
  ditch_depth: 0.6
  guardrails: true
  pole_spacing_m: 0.0
  sign_spacing_m: 900.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 2200.0
  tree_density: 0
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 3.0
  truck_share: 0.3
changes:
  - kind: mow_grass
    start_m: 380.0
    end_m: 900.0
    mow_height_m: 0.7
    side: left
