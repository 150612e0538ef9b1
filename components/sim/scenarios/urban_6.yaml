# urban arterial 6: dense buildings, curbs, parked cars, cross streets
category: urban
description: "urban arterial 6: dense buildings, curbs, parked cars, cross streets"
length_m: 3400.0
speed_kph: 55.0
road:
  segments:
    - "line 1200"
  lanes: 2
  lane_width: 3.66
  shoulder_width: 2.6
  median: grass
  median_width: 6.0
  surface: concrete
  markings: paint
  grade_amplitude: 0.01
  grade_wavelength_m: 800.0
  superelevation: 0.01
  start_easting: 620250.0
  start_northing: 3457740.0
  start_heading_deg: 95.0
roadside:
  grass_height: 0.08
  terrain_relief: 0.5
  ditch_depth: 0.0
  guardrails: false
  pole_spacing_m: 40.0
  sign_spacing_m: 150.0
  gantry_spacing_m: 0.0
  overpass_spacing_m: 0.0
  tree_density: 0.004
  building_density: 0.0
  mile_marker_spacing_m: 0.0
  urban: true
traffic:
  vehicles_per_km: 22.0
  truck_share: 0.4
