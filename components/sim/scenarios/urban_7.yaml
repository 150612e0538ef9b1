# urban arterial 7: dense buildings, curbs, parked cars, cross streets
category: urban
description: "urban arterial 7: dense buildings, curbs, parked cars, cross streets"
length_m: 3400.0
speed_kph: 60.0
road:
  segments:
    - "line 400"
    - "clothoid 60 600"
    - "arc 150 600"
    - "clothoid 60 0"
    - "line 300"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 2.6
  median: barrier
  median_width: 2.0
  surface: asphalt
  markings: worn_paint
  grade_amplitude: 0.01
  grade_wavelength_m: 800.0
  superelevation: 0.01
  start_easting: 624500.0
  start_northing: 3461000.0
  start_heading_deg: -60.0
roadside:
  grass_height: 0.08
  terrain_relief: 0.5
  ditch_depth: 0.0
  guardrails: false
  pole_spacing_m: 40.0
  sign_spacing_m: 150.0
  gantry_spacing_m: 600.0
  overpass_spacing_m: 900.0
  tree_density: 0.004
  building_density: 0.0
  mile_marker_spacing_m: 0.0
  urban: true
traffic:
  vehicles_per_km: 24.0
  truck_share: 0.3
