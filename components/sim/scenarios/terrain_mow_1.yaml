# roadside grass mown by 0.3 m (right side)
category: terrain
description: "roadside grass mown by 0.3 m (right side)"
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
  median_width: 16.0
  surface: asphalt
  markings: worn_paint
  grade_amplitude: 0.025
  grade_wavelength_m: 1600.0
  superelevation: 0.025
  start_easting: 628500.0
  start_northing: 3443620.0
  start_heading_deg: 15.0
roadside:
  grass_height: 0.47
  terrain_relief: 5.5
  ditch_depth: 0.8
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 5.0
  truck_share: 0.35
changes:
  - kind: mow_grass
    start_m: 300.0
    end_m: 850.0
    mow_height_m: 0.3
    side: right
