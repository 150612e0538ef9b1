# lane markings repainted with a shift
category: repavement
description: "lane markings repainted with a shift"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 700"
    - "clothoid 150 -3000"
    - "arc 700 -3000"
    - "clothoid 150 0"
    - "line 400"
  lanes: 3
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 12.0
  surface: asphalt
  markings: paint
  grade_amplitude: 0.005
  grade_wavelength_m: 1600.0
  superelevation: 0.02
  start_easting: 612500.0
  start_northing: 3468000.0
  start_heading_deg: 140.0
roadside:
  grass_height: 0.4
  terrain_relief: 1.5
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
changes:
  - kind: shift_markings
    start_m: 400.0
    end_m: 900.0
    lateral_shift_m: -0.8
    longitudinal_shift_m: 6.0
