# Roll control with a reaction wheel: the fin-tab rocket's airframe, mass, motor and turbulent wind
# (rockets/fin_tabs_114in.yaml) without the tabs. A wheel on the roll axis in the avionics bay takes
# the roll torque of the fins' 0.005 deg misalignment; a roll-rate PID asks for a body torque (N m).
# The misalignment's torque always turns the same way, so the wheel's momentum grows through the
# flight (fastest at high dynamic pressure) and a wheel can only hold roll as long as it has speed
# left: this one is sized to stay below its speed limit (fly --json reports its peak speed,
# momentum and saturation time; with a 0.02 deg misalignment it saturates). Stations in m from the nose tip.
name: Reaction-wheel roll control (114 in airframe)
description: >
  6-inch airframe, tangent-ogive nose, four trapezoidal fins misaligned 0.005 deg, Cesaroni M1670,
  roll held by a reaction wheel from rail exit to apogee.

body:
  diameter: 0.1524
  nose: {shape: tangent_ogive, length: 0.762}
  tube_length: 2.1336            # 114 in overall

fins:
  - name: fins
    count: 4
    root_chord: 0.305
    tip_chord: 0.102
    span: 0.152
    sweep_length: 0.178
    thickness: 0.00476           # 3/16 in plywood-and-glass
    profile: rounded
    station: 2.565
    theta_deg: 0
    cant_deg: 0.005              # build misalignment (a well-aligned airframe): the roll disturbance

mass:
  wet:
    mass: 22.456
    cg: 1.812
    inertia: [0.078, 17.10, 17.10]
  dry:
    mass: 19.500
    cg: 1.740
    inertia: [0.070, 15.20, 15.20]

motor:
  file: data/Cesaroni_M1670.eng
  propellant_mass: 2.956
  propellant_station: 2.35
  nozzle_station: 2.90

parachutes:
  - name: drogue
    cd: 1.5
    diameter: 0.9144              # 36 in
    trigger: apogee
    delay: 1.0
  - name: main
    cd: 2.2
    diameter: 2.438               # 96 in
    trigger: {altitude: 300}
    delay: 1.0

environment:
  site: {latitude: 32.94, longitude: -106.91, elevation: 1401, date: 2026-06-20T14:00:00Z}
  rail: {length: 5.18, elevation_deg: 87, azimuth_deg: 90, button_station: 1.60}
  atmosphere: {model: isa}
  wind:
    speed: 4.0
    reference_height: 10.0
    direction_deg: 180           # blowing toward the west
    veer_deg: 10
    turbulence: {intensity: 0.1, correlation: 0.9, vertical_scale: 0.5, seed: 114}

simulation:
  dt: 0.01
  dt_descent: 0.05

# The wheel: a 2e-3 kg m^2 rotor (a 0.47 kg rim of 65 mm radius), 0.5 N m motor, 1000 rad/s
# (9550 rpm): it stores 2 N m s, twice what the misalignment asks for on this flight.
actuators:
  - type: reaction_wheel
    name: wheel
    rate_hz: 200
    axis: [1.0, 0.0, 0.0]
    inertia: 0.002
    max_torque: 0.5
    max_speed: 1000.0
    time_constant: 0.01          # motor torque lag, s
controller:
  type: pid
  name: roll
  rate_hz: 200
  enable: rail_exit
  disable: apogee
  loops:                         # body torque (N m) from the roll rate (rad/s)
    - {axis: roll, signal: roll_rate, kp: 2.0, ki: 10.0, output_limit: 0.5}
