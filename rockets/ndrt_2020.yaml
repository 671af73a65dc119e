# NDRT 2020: the Notre Dame Rocket Team flight of 2020-02-23 (Three Oaks, MI),
# entered in gncsim's schema from the fact sheet of RocketPy's acceptance case
# (FLIGHTS.md section 2; data and licence in rockets/data/SOURCES.md).
# Stations are metres from the nose tip, positive aft.
#
# What comes from where:
# - geometry (2.3): diameter 0.203, tangent ogive 0.610, boat tail top at
#   station 2.524366 (length 0.127, aft radius 0.0775), three flat-plate fins
#   (root LE 2.37927, sweep = root - tip);
# - mass (2.5 DERIVED): the wet and dry mass properties exactly as RocketPy
#   models them, including its legacy motor positions: propellant CG at
#   station 3.44175 and nozzle exit at 3.83971, 1.19 m aft of the boat tail.
#   As modelled the rocket has a static margin near zero at lift-off
#   (RocketPy: -0.18 cal at Mach 0);
# - motor (2.2): Cesaroni L1395, the whole curve (burn 3.45 s);
# - drag (2.3): constant Cd 0.44, power on and off;
# - parachutes (2.4): drogue CdS 0.437795 m^2 at apogee, main 16.052493 m^2
#   at 167.64 m (550 ft) on descent, each 1 s to open;
# - environment (2.1): site, launch hour, ERA5 file (bilinear in lat/lon),
#   rail 3.353 m vertical heading 181 deg, upper button at station 1.12971
#   (travel 0.643 m), gravity 9.81 m/s^2 constant.
name: NDRT 2020
description: >
  Notre Dame Rocket Team 2020 launch: Cesaroni L1395, tangent ogive nose,
  three fins, drogue at apogee and main at 550 ft. ERA5 weather of the
  launch hour. Measured by a Raven altimeter (rockets/data/ndrt_2020_flight_data.csv).

body:
  diameter: 0.203
  nose: {shape: tangent_ogive, length: 0.610}
  tube_length: 1.914366          # boat tail starts at station 2.524366
  tail: {length: 0.127, aft_diameter: 0.155}

fins:
  - name: fins
    count: 3
    root_chord: 0.152
    tip_chord: 0.0762
    span: 0.165
    sweep_length: 0.0758         # root minus tip chord
    profile: square              # flat plate
    station: 2.37927             # root leading edge

mass:
  wet:                           # at ignition
    mass: 23.320999
    cg: 1.607670
    inertia: [0.161446, 94.243139, 94.243139]   # [roll, pitch, yaw] about the CG, kg m^2
  dry:                           # at burnout
    mass: 20.846
    cg: 1.389913
    inertia: [0.15982, 84.850470, 84.850470]

motor:
  file: data/Cesaroni_4895L1395-P.eng
  propellant_mass: 2.474999
  propellant_station: 3.44175
  nozzle_station: 3.83971
  nozzle_diameter: 0.0495           # RocketPy's nozzle_radius 49.5/2000 m (power-on base drag of the estimator)

parachutes:
  - name: drogue
    cd_area: 0.437795            # 1.5 x pi x (0.6096 m)^2 / 4
    trigger: apogee
    delay: 1.0
  - name: main
    cd_area: 16.052493           # 2.2 x pi x (3.048 m)^2 / 4
    trigger: {altitude: 167.64}
    delay: 1.0

environment:
  site: {latitude: 41.775447, longitude: -86.572467, elevation: 206, date: 2020-02-23T16:00:00Z}
  rail: {length: 3.353, elevation_deg: 90, azimuth_deg: 181, button_station: 1.12971}
  atmosphere: {model: era5, file: data/ndrt_2020_weather_data_ERA5.nc, horizontal: bilinear}
  gravity: 9.81

aero:
  source: estimator
  drag_curve:
    constant_cd: 0.44

simulation:
  dt: 0.01
  dt_descent: 0.05
