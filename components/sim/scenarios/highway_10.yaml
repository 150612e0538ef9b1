# typical interstate 10: long homogeneous stretches
category: highway
description: "typical interstate 10: long homogeneous stretches"
length_m: 3400.0
speed_kph: 105.0
road:
  segments:
    - "line 1500"
    - "clothoid 200 4000"
    - "arc 600 4000"
    - "clothoid 200 0"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 16.0
  surface: asphalt
  markings: worn_paint
  grade_amplitude: 0.02
  grade_wavelength_m: 1600.0
  superelevation: 0.02
  start_easting: 600500.0
  start_northing: 3464500.0
  start_heading_deg: 35.0
roadside:
  grass_height: 0.4
  terrain_relief: 4.5
  ditch_depth: 0.8
  guardrails: true
  pole_spacing_m: 0.0
  sign_spacing_m: 900.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 5.0
  truck_share: 0.3
