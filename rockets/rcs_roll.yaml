# Roll control with cold-gas thrusters: the fin-tab rocket's airframe, mass, motor and turbulent
# wind (rockets/fin_tabs_114in.yaml) without the tabs. Two pairs of nitrogen thrusters at the CG's
# station, on the body surface, fire tangentially (a positive and a negative roll couple); a
# roll-rate PID asks for a roll torque (N m) and a couple opens when it exceeds the threshold,
# for at least the minimum on-time (the minimum impulse bit). The gas used leaves the vehicle's
# mass (fly --json: propellant_used_kg). Stations in m from the nose tip.
name: RCS roll control (114 in airframe)
description: >
  6-inch airframe, tangent-ogive nose, four trapezoidal fins misaligned 0.01 deg, Cesaroni M1670,
  roll held by four cold-gas thrusters from rail exit to apogee.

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
    cant_deg: 0.01              # build misalignment (a well-aligned airframe): the roll disturbance

mass:                            # with the RCS gas (its use comes off this mass in flight)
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

# Four 4 N nitrogen thrusters (Isp 65 s) at station 1.80 m, radius 0.0762 m: thrusters 0 and 1 push
# +z at y = +r and -z at y = -r (a +roll couple, 0.61 N m), thrusters 2 and 3 the reverse.
actuators:
  - type: rcs
    name: rcs
    rate_hz: 200
    thrusters:
      - {position: [1.80, 0.0762, 0.0], direction: [0, 0, 1], thrust: 4.0}
      - {position: [1.80, -0.0762, 0.0], direction: [0, 0, -1], thrust: 4.0}
      - {position: [1.80, 0.0762, 0.0], direction: [0, 0, -1], thrust: 4.0}
      - {position: [1.80, -0.0762, 0.0], direction: [0, 0, 1], thrust: 4.0}
    min_on_time: 0.01            # s: minimum impulse bit 0.04 N s per thruster
    valve_delay: 0.005           # s
    isp: 65.0
    threshold: 0.05              # N m of commanded roll torque before a couple fires
controller:
  type: pid
  name: roll
  rate_hz: 200
  enable: rail_exit
  disable: apogee
  loops:                         # roll torque (N m) from the roll rate (rad/s)
    - {axis: roll, signal: roll_rate, kp: 1.0, ki: 2.0, output_limit: 1.0}
