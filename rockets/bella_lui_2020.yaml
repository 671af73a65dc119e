# EPFL Bella Lui 2020: the ERT "Kaltbrunn" flight of 2020-02-22 (Kaltbrunn, CH),
# entered in gncsim's schema from the fact sheet of RocketPy's acceptance case
# (FLIGHTS.md section 3; data and licence in rockets/data/SOURCES.md).
# Stations are metres from the nose tip, positive aft.
#
# What comes from where:
# - geometry (3.3): diameter 0.156, tangent ogive 0.242, boat tail top at
#   station 2.6276 (length 0.050, aft radius 0.0675), three flat-plate fins
#   (root LE 2.292, sweep = root - tip);
# - mass (3.5 DERIVED): the wet and dry mass properties exactly as RocketPy
#   models them, including its legacy motor positions: propellant CG at
#   station 3.6776 (1 m aft of the boat tail) and nozzle exit at 3.8132;
# - motor (3.2): AeroTech K828FJ, the curve clipped at the 2.43 s burn time;
# - drag (3.3): the Cd(Mach) table of the acceptance case, power on and off
#   (rockets/data/bella_lui_drag.csv);
# - parachute (3.4): one drogue, CdS pi/4 m^2 at apogee, 1 s to open;
# - environment (3.1): site, launch hour, ERA5 file (bilinear in lat/lon),
#   rail 4.2 m at 89 deg heading 45 deg, upper button at station 1.442
#   (travel 1.8288 m), gravity 9.81 m/s^2 constant.
name: Bella Lui 2020
description: >
  EPFL Rocket Team Bella Lui, Kaltbrunn 2020: AeroTech K828FJ, tangent ogive
  nose, three fins, one drogue at apogee. ERA5 weather of the launch hour.
  Measured log: rockets/data/bella_lui_flight_data_filtered.csv.

body:
  diameter: 0.156
  nose: {shape: tangent_ogive, length: 0.242}
  tube_length: 2.3856            # boat tail starts at station 2.6276
  tail: {length: 0.050, aft_diameter: 0.135}

fins:
  - name: fins
    count: 3
    root_chord: 0.280
    tip_chord: 0.125
    span: 0.200
    sweep_length: 0.155          # root minus tip chord
    profile: square              # flat plate
    station: 2.292               # root leading edge

mass:
  wet:                           # at ignition
    mass: 19.050772
    cg: 1.693954
    inertia: [0.065451, 5.404883, 5.404883]     # [roll, pitch, yaw] about the CG, kg m^2
  dry:                           # at burnout
    mass: 18.227
    cg: 1.604303
    inertia: [0.064244, 2.001506, 2.001506]

motor:
  file: data/AeroTech_K828FJ.eng
  clip_time: 2.43
  propellant_mass: 0.823772
  propellant_station: 3.6776
  nozzle_station: 3.8132
  nozzle_diameter: 0.0889           # RocketPy's nozzle_radius 44.45 mm (power-on base drag of the estimator)

parachutes:
  - name: drogue
    cd_area: 0.785398            # pi / 4
    trigger: apogee
    delay: 1.0

environment:
  site: {latitude: 47.213476, longitude: 9.003336, elevation: 407, date: 2020-02-22T13:00:00Z}
  rail: {length: 4.2, elevation_deg: 89, azimuth_deg: 45, button_station: 1.442}
  atmosphere: {model: era5, file: data/bella_lui_weather_data_ERA5.nc, horizontal: bilinear}
  gravity: 9.81

aero:
  source: estimator
  drag_curve:
    power_off: data/bella_lui_drag.csv
    power_on: data/bella_lui_drag.csv

simulation:
  dt: 0.01
  dt_descent: 0.05
