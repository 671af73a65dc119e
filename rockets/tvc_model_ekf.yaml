# The TVC example (tvc_model.yaml) with an IMU, a barometer and a GPS, and the error-state EKF with pad
# alignment (docs/navigation.md): the attitude PID holds the gimbal on the EKF's estimate instead of the truth.
# A model rocket that flies on thrust vector control: a two-axis gimballed motor and a pitch/yaw
# attitude PID hold it vertical during the burn. Its three small fins (30 mm span) do not make it
# stable: the static margin is -0.3 cal at lift-off and near zero after burnout, so without the
# gimbal it tilts over 30 deg during the burn; they only damp its coast to apogee, where the
# gimbal has no authority. The thrust curve is a hand-written flat F-class curve
# (data/tvc_demo_F30.csv).
name: TVC model with sensors and EKF
body: {diameter: 0.076, nose: {shape: ogive, length: 0.18}, tube_length: 0.62}
fins:
  - {name: fins, count: 3, root_chord: 0.08, tip_chord: 0.04, span: 0.03, sweep_length: 0.04,
     thickness: 0.002, profile: square, station: 0.72, theta_deg: 0}
mass:
  wet: {mass: 1.25, cg: 0.46, inertia: [0.0012, 0.075, 0.075]}
  dry: {mass: 1.15, cg: 0.44, inertia: [0.0011, 0.070, 0.070]}
motor: {file: data/tvc_demo_F30.csv, nozzle_station: 0.80, propellant_mass: 0.10, propellant_station: 0.72}
parachutes:
  - {name: main, cd: 1.5, diameter: 0.6, trigger: apogee, delay: 0.5}
environment:
  site: {latitude: 32.94, longitude: -106.91, elevation: 1401}
  rail: {length: 1.0, elevation_deg: 90}
  atmosphere: {model: isa}
  wind: {speed: 3.0, reference_height: 10.0, direction_deg: 0,
         turbulence: {intensity: 0.1, correlation: 0.9, vertical_scale: 0.5, seed: 7}}
simulation: {dt: 0.005, dt_descent: 0.05, max_time: 120}
sensors:
  seed: 7
  imu:
    rate_hz: 200                 # the filter and the attitude PID run at the IMU's rate
    station: 0.40
    gyro: {bias_deg_per_s: [0.05, -0.03, 0.02], arw_deg_per_rt_h: [0.3, 0.3, 0.3], range_deg_per_s: 2000}
    accelerometer: {bias_mps2: [0.05, 0.05, 0.05], vrw_mps_per_rt_h: [0.04, 0.04, 0.04], range_mps2: 156.9}
  barometer: {rate_hz: 50, noise_pa: 2.0}
  gps: {rate_hz: 10, horizontal_accuracy_m: 2.5, vertical_accuracy_m: 5.0, station: 0.30}
navigation: {type: ekf}
actuators:
  - {type: tvc, name: gimbal, rate_hz: 200, time_constant: 0.02, rate_limit_deg: 200, max_deflection_deg: 8}
controller:
  type: pid
  name: attitude
  rate_hz: 100
  enable: rail_exit
  disable: burnout
  loops:                         # gimbal angle (rad) from the tilt from vertical (rad) and its rate
    - {axis: pitch, signal: pitch_angle, kp: 1.0, kd: 0.15, output_limit: 0.14}
    - {axis: yaw, signal: yaw_angle, kp: 1.0, kd: 0.15, output_limit: 0.14}
