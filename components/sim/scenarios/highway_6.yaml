# typical interstate 6: long homogeneous stretches
category: highway
description: "typical interstate 6: long homogeneous stretches"
length_m: 3400.0
speed_kph: 105.0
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
  grade_amplitude: 0.025
  grade_wavelength_m: 1600.0
  superelevation: 0.03
  start_easting: 620500.0
  start_northing: 3450740.0
  start_heading_deg: 80.0
roadside:
  grass_height: 0.4
  terrain_relief: 5.5
  ditch_depth: 0.8
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 5.0
  truck_share: 0.4
