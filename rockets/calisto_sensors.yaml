# Calisto: the getting-started rocket of RocketPy's documentation, entered in
# gncsim's schema from the fact sheet of its parameters (rockets/data/SOURCES.md).
# Stations are metres from the nose tip, positive aft. Reference run: ISA, no wind.
name: Calisto with sensors
description: >
  Cesaroni Pro75 M1670, von Karman nose, four canted fins, drogue at apogee and
  main at 800 m. Drag from the published Cd(Mach) curve.

body:
  diameter: 0.127
  nose: {shape: von_karman, length: 0.55829}
  tube_length: 1.914366          # boat tail starts at station 2.472656
  tail: {length: 0.060, aft_diameter: 0.087}

fins:
  - name: fins
    count: 4
    root_chord: 0.120
    tip_chord: 0.060
    span: 0.110
    sweep_length: 0.060          # trailing edge square to the body
    thickness: 0.0108            # NACA 0012 at the mean chord (0.09 m)
    profile: airfoil
    station: 2.32756             # root leading edge
    cant_deg: 0.5

mass:
  wet:                           # at ignition (rocket + motor + propellant)
    mass: 19.196912
    cg: 1.498798
    inertia: [0.037942, 9.379959, 9.379959]   # [roll, pitch, yaw] about the CG, kg m^2
  dry:                           # at burnout
    mass: 16.241
    cg: 1.382825
    inertia: [0.036, 7.864455, 7.864455]

motor:
  file: data/Cesaroni_M1670.eng
  propellant_mass: 2.955912
  propellant_station: 2.136
  nozzle_station: 2.533

parachutes:
  - name: drogue
    cd_area: 1.0
    trigger: apogee
    delay: 1.5
  - name: main
    cd_area: 10.0
    trigger: {altitude: 800}
    delay: 1.5

environment:
  site: {latitude: 32.990254, longitude: -106.974998, elevation: 1400, date: 2019-06-20T12:00:00Z}
  rail: {length: 5.2, elevation_deg: 85, azimuth_deg: 0, button_station: 1.1962}
  atmosphere: {model: isa}
  # The reference run uses the WGS-84 gravity at the pad (1400 m ASL, 33 deg N).
  gravity: 9.79133

aero:
  source: estimator
  drag_curve:
    power_off: data/calisto_power_off_drag.csv
    power_on: data/calisto_power_on_drag.csv

simulation:
  dt: 0.01
  dt_descent: 0.05

# Flight software: the example sensors of the paper (section VI). Stations from the nose tip.
sensors:
  seed: 2026                        # each flight and sensor draws its own noise stream from it
  imu:                              # eqs. (22)–(24), in the avionics bay
    rate_hz: 100
    station: 1.0
    offset: [0.02, 0.0]
    gyro:
      scale_factor: [0.01, 0.01, 0.01]
      bias_deg_per_s: [0.05, -0.03, 0.02]
      arw_deg_per_rt_h: [0.3, 0.3, 0.3]
      range_deg_per_s: 2000
    accelerometer:                  # the paper's b_a, SF and VRW after eq. (24)
      scale_factor: [0.01, 0.01, 0.01]
      bias_mps2: [0.05, 0.05, 0.05]
      vrw_mps_per_rt_h: [0.033, 0.039, 0.039]
      range_mps2: 156.9             # a ±16 g part
  barometer: {rate_hz: 50, noise_pa: 2.0, resolution_pa: 1.0, lag_s: 0.05}
  gps: {rate_hz: 10, horizontal_accuracy_m: 2.5, vertical_accuracy_m: 5.0, velocity_accuracy_mps: 0.1,
        output_probability: 0.95, latency_s: 0.1, station: 0.4}
  magnetometer:                     # the paper's S_I, b_HI and sigma after eq. (26)
    rate_hz: 50
    soft_iron: [[1.05, 0.02, 0.00], [0.02, 0.98, 0.01], [0.00, 0.01, 1.03]]
    hard_iron_nT: [30, -20, 15]
    noise_nT: 10
navigation: {type: ekf}
