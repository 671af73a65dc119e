# Monte Carlo of the fin-tab roll example closed on the EKF (rockets/fin_tabs_114in_ekf.yaml) for
# `gncsim montecarlo`: the build, the pad and the day as in rockets/calisto_montecarlo.yaml, and the
# sensors' uncertainty (docs/montecarlo.md, flight-software parameters). Every flight draws its own
# sensor noise from the run seed and sensors.seed. Gaussians are 3-sigma about the rocket's value.
rocket: fin_tabs_114in_ekf.yaml
description: >
  Mass and CG within a few percent, +-2.5 % impulse, +-10 % drag, rail 87 +- 1 deg, 0 to 6 m/s of
  wind from any direction, IMU noise, GPS accuracy and GPS dropouts from a part's datasheet range, the navigation
  covariance scale, and the tab servos' limits and lag (the paper's Monte Carlo list).
samples: 100
seed: 114
dispersions:
  sampling: lhs
  parameters:
    k_ca: {gaussian: 0.10}
    wet_mass: {gaussian: 0.40}                   # kg; the dry mass follows
    wet_cg: {gaussian: 0.02}                     # m
    total_impulse: {gaussian: 160.0}             # N s
    rail_elevation: {gaussian: 1.0}              # deg (87 nominal)
    wind_speed: {uniform: [0.0, 6.0]}            # m/s at 10 m
    wind_direction: {uniform: [0.0, 360.0]}      # deg
    turbulence_intensity: {uniform: [0.05, 0.15]}
    gps_horizontal_accuracy: {uniform: [1.5, 5.0]}   # m
    gps_output_probability: {uniform: [0.7, 1.0]}
    barometer_noise: {uniform: [1.0, 5.0]}       # Pa
    accelerometer_noise_scale: {uniform: [0.5, 2.0]}  # times the part's VRW
    gyro_noise_scale: {uniform: [0.5, 2.0]}           # times the part's ARW
    navigation_covariance_scale: {uniform: [0.8, 1.5]}
    actuator_max_deflection: {uniform: [8.0, 10.0]}   # deg (10 nominal)
    actuator_rate_limit: {uniform: [200.0, 300.0]}    # deg/s (300 nominal)
    actuator_time_constant: {uniform: [0.008, 0.015]} # s (0.01 nominal)
