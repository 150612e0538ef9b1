# road widened with new pavement
category: repavement
description: "road widened with new pavement"
length_m: 3400.0
speed_kph: 110.0
road:
  segments:
    - "line 600"
    - "clothoid 150 2500"
    - "arc 500 2500"
    - "clothoid 150 0"
    - "line 600"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 3.0
  median: grass
  median_width: 24.0
  surface: concrete
  markings: paint
  grade_amplitude: 0.015
  grade_wavelength_m: 1000.0
  superelevation: 0.03
  start_easting: 620000.0
  start_northing: 3475240.0
  start_heading_deg: -110.0
roadside:
  grass_height: 0.3
  terrain_relief: 3.5
  ditch_depth: 0.6
  guardrails: false
  pole_spacing_m: 0.0
  sign_spacing_m: 1100.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 2200.0
  tree_density: 0.001
  building_density: 0.002
  mile_marker_spacing_m: 1609.344
  urban: false
traffic:
  vehicles_per_km: 3.0
  truck_share: 0.4
changes:
  - kind: widen_road
    start_m: 350.0
    end_m: 900.0
    lateral_shift_m: 1.8
