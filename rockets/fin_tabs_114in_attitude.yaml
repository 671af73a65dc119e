# Attitude hold on the fin-tab rocket (rockets/fin_tabs_114in.yaml): the same airframe, motor and
# turbulent wind, launched from a vertical rail. The four tabs hold the roll rate near zero and the
# tilt from vertical near zero on ascent: one PID loop per axis, the pitch and yaw loops on the tilt
# angles (signals pitch_angle, yaw_angle, tilt of body x from the vertical) with their rates as the
# derivative. Without control the rocket weathercocks into the wind and its gravity turn grows; with
# it the tilt stays within a few degrees until the dynamic pressure fades near apogee.

name: Fin-tab rocket (114 in), attitude hold
description: >
  6-inch airframe, tangent-ogive nose, four trapezoidal fins with trailing tabs,
  Cesaroni M1670, drogue at apogee, main at 300 m.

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
    cant_deg: 0.2                # build misalignment: the roll disturbance the tabs cancel
  - name: tabs
    count: 4
    root_chord: 0.051
    tip_chord: 0.051
    span: 0.076
    sweep_length: 0.0
    thickness: 0.00318
    profile: square
    station: 2.835
    theta_deg: 0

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
  rail: {length: 5.18, elevation_deg: 90, azimuth_deg: 90, button_station: 1.60}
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

# Roll and attitude control: the four tabs (fin set 1) on servos. Commands are virtual deflections
# (rad); the default mixer gives tab i the deflection roll + pitch cos(theta_i) + yaw sin(theta_i):
# with the tabs at 0, 90, 180 and 270 deg each takes the roll and one of pitch or yaw, so the limits
# below add up to at most 0.17 rad (9.7 deg), inside the tabs' 10 deg.
actuators:
  - type: fin_servos
    name: tabs
    fin_set: 1
    rate_hz: 400
    time_constant: 0.01          # first-order servo, s
    rate_limit_deg: 300
    max_deflection_deg: 10
    resolution_deg: 0.1
controller:
  type: pid
  name: attitude
  rate_hz: 200
  enable: rail_exit
  disable: apogee
  loops:
    - {axis: roll, signal: roll_rate, kp: 0.03, ki: 0.3, output_limit: 0.05}
    - {axis: pitch, signal: pitch_angle, kp: 4.0, kd: 0.4, output_limit: 0.12}
    - {axis: yaw, signal: yaw_angle, kp: 4.0, kd: 0.4, output_limit: 0.12}
