# road widened with new pavement
category: repavement
description: "road widened with new pavement"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 500"
    - "clothoid 80 900"
    - "arc 250 900"
    - "clothoid 80 0"
    - "line 800"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 20.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.01
  grade_wavelength_m: 1900.0
  superelevation: 0.025
  start_easting: 616750.0
  start_northing: 3471620.0
  start_heading_deg: 95.0
roadside:
  grass_height: 0.45
  terrain_relief: 2.5
  ditch_depth: 0.9
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1000.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.001
  building_density: 0.0
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 6.0
  truck_share: 0.35
changes:
  - kind: widen_road
    start_m: 300.0
    end_m: 800.0
    lateral_shift_m: 3.66
