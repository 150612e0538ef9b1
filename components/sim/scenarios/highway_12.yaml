# typical interstate 12: long homogeneous stretches
category: highway
description: "typical interstate 12: long homogeneous stretches"
length_m: 3400.0
speed_kph: 115.0
road:
  segments:
    - "line 2000"
    - "arc 800 6000"
    - "line 600"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 20.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.005
  grade_wavelength_m: 1000.0
  superelevation: 0.03
  start_easting: 608000.0
  start_northing: 3471740.0
  start_heading_deg: 140.0
roadside:
  grass_height: 0.3
  terrain_relief: 1.5
  ditch_depth: 0.6
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 1500.0
  overpass_spacing_m: 2200.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 3.0
  truck_share: 0.4
