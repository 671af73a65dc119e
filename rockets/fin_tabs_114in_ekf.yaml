# The fin-tab roll example (fin_tabs_114in.yaml) flown on its own sensors: an IMU in the avionics bay,
# a barometer and a GPS, and the error-state EKF with pad alignment (docs/navigation.md). The roll PID
# reads the EKF's estimate instead of the truth, at the IMU's 200 Hz: at 100 Hz the
# example's gains lose their margin at maximum dynamic pressure (|p| peaks of 6-8 deg/s, or a limit cycle),
# so the plant steps at 200 Hz too (simulation.dt 0.005). Everything else is the example's.
# A 114-inch (2.896 m) four-fin rocket in the fin-tab layout: four fixed fins with
# a small movable tab behind each one. The tabs are their own fin set, aligned
# with the fins (same theta), so flight software can deflect each tab on its
# own through the actuator interface (fin panels 4-7 in the order of the sets).
# Stations are metres from the nose tip, positive aft.
name: Fin-tab rocket (114 in) with sensors and EKF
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
  rail: {length: 5.18, elevation_deg: 87, azimuth_deg: 90, button_station: 1.60}
  atmosphere: {model: isa}
  wind:
    speed: 4.0
    reference_height: 10.0
    direction_deg: 180           # blowing toward the west
    veer_deg: 10
    turbulence: {intensity: 0.1, correlation: 0.9, vertical_scale: 0.5, seed: 114}

simulation:
  dt: 0.005                      # the IMU's 200 Hz
  dt_descent: 0.05

# Roll control: the four tabs (fin set 1) on servos, a roll-rate PID from rail exit to apogee.
# Commands are virtual deflections (rad); the mixer gives every tab the roll command.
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
  name: roll
  rate_hz: 200                  # on the estimate, at the IMU's rate
  enable: rail_exit
  disable: apogee
  loops:
    - {axis: roll, signal: roll_rate, kp: 0.03, ki: 0.3, output_limit: 0.1745}

# Flight software sensors (docs/navigation.md): a consumer-grade IMU at 200 Hz in the avionics bay,
# a barometer and a GPS; the EKF estimate is what the roll controller reads.
sensors:
  seed: 114
  imu:
    rate_hz: 200
    station: 1.40
    gyro: {scale_factor: [0.005, 0.005, 0.005], bias_deg_per_s: [0.05, -0.03, 0.02],
           arw_deg_per_rt_h: [0.3, 0.3, 0.3], range_deg_per_s: 2000}
    accelerometer: {scale_factor: [0.005, 0.005, 0.005], bias_mps2: [0.05, 0.05, 0.05],
                    vrw_mps_per_rt_h: [0.04, 0.04, 0.04], range_mps2: 156.9}
  barometer: {rate_hz: 50, noise_pa: 2.0, resolution_pa: 1.0, lag_s: 0.05}
  gps: {rate_hz: 10, horizontal_accuracy_m: 2.5, vertical_accuracy_m: 5.0, velocity_accuracy_mps: 0.1,
        output_probability: 0.95, latency_s: 0.1, station: 1.0}
navigation: {type: ekf}

# Trajectory design and gain scheduling (gncsim design, docs/design.md): the reference from rail exit to
# apogee that keeps the drift small for little tab effort, and an LQR gain at 10 breakpoints on the
# velocity fraction. `gncsim design` writes designs/fin_tabs_114in/schedule.json; its controller.yaml
# flies it (controller: {type: scheduled, schedule: ...}).
design:
  segments: 80   # 80: the forward integration of the optimal control within 1 % (50: 1.9 %; docs/design.md)
  breakpoints: 10
  objective: {control_effort: 1.0, control_rate: 0.1, drift: 1.0}
  constraints: {max_alpha_deg: 8}
  gains:
    # LQR weights on (yaw_angle, yaw_rate) and the command: R = 2 keeps the pitch/yaw loop stable on an estimate
    # one sample late (spectral radius 0.9999 at most; R = 1 gives 1.037 at peak q and loses the tabs on the EKF)
    weights: {Q: [[1000, 0], [0, 1]], R: [[2]]}
    roll_weights: {Q: [[1, 0], [0, 0.0025]], R: [[4]]}  # roll LQR per breakpoint on (roll_angle, roll_rate); or roll: [kp, kd]
