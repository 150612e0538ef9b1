# roadside grass mown by 0.6 m (left side)
category: terrain
description: "roadside grass mown by 0.6 m (left side)"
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
  median_width: 24.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.025
  grade_wavelength_m: 1900.0
  superelevation: 0.02
  start_easting: 612750.0
  start_northing: 3461000.0
  start_heading_deg: 140.0
roadside:
  grass_height: 0.85
  terrain_relief: 5.5
  ditch_depth: 0.9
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
  - kind: mow_grass
    start_m: 500.0
    end_m: 900.0
    mow_height_m: 0.6
    side: left
