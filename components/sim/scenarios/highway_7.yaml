# typical interstate 7: long homogeneous stretches
category: highway
description: "typical interstate 7: long homogeneous stretches"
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
  grade_amplitude: 0.005
  grade_wavelength_m: 1900.0
  superelevation: 0.02
  start_easting: 624750.0
  start_northing: 3454000.0
  start_heading_deg: 15.0
roadside:
  grass_height: 0.45
  terrain_relief: 1.5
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
