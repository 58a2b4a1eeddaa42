# gici-sim scenario: every parameter of the run (loading this file repeats it).
# Units in the key names; angles in degrees; times GPST; body frame FRD.
seed: 1
nav_file: "rtk-kamakura/SEPT2650.21P"
start: "2021-09-22 06:30:00.000000000"
trajectory:
  start_lat_deg: 35.31
  start_lon_deg: 139.53
  start_h_m: 40
  heading_deg: 30
  rate_hz: 100
  max_accel_m_s2: 1.5
  max_decel_m_s2: 2
  ramp_s: 1
  roll_deg_per_m_s2: 0.4
  pitch_deg_per_m_s2: 0.3
  segments:
    - {kind: stop, duration_s: 20}
    - {kind: accelerate, speed_m_s: 10}
    - {kind: cruise, distance_m: 150}
    - {kind: accelerate, speed_m_s: 5}
    - {kind: turn, angle_deg: 90, radius_m: 12}
    - {kind: accelerate, speed_m_s: 12}
    - {kind: cruise, distance_m: 300}
    - {kind: accelerate, speed_m_s: 6}
    - {kind: turn, angle_deg: -90, radius_m: 15}
    - {kind: cruise, distance_m: 100}
    - {kind: decelerate}
    - {kind: stop, duration_s: 15}
    - {kind: accelerate, speed_m_s: 7}
    - {kind: turn, angle_deg: 180, radius_m: 20}
    - {kind: accelerate, speed_m_s: 11}
    - {kind: cruise, distance_m: 250}
    - {kind: accelerate, speed_m_s: 5}
    - {kind: turn, angle_deg: -90, radius_m: 10}
    - {kind: cruise, duration_s: 20}
    - {kind: decelerate}
    - {kind: stop, duration_s: 20}
imu:
  enabled: true
  gyro_noise_density_rad_s_sqrt_hz: 0.0002443460952792061
  accel_noise_density_m_s2_sqrt_hz: 0.00171616375
  gyro_bias_random_walk_rad_s_sqrt_s: 9.696273622190719e-07
  accel_bias_random_walk_m_s2_sqrt_s: 3.92266e-05
  gyro_turn_on_bias_deg_s: 0.1
  accel_turn_on_bias_mg: 5
  gyro_scale_ppm: 0
  accel_scale_ppm: 0
  jitter_s: 0
lever_arm_b_m: [0.4, 0, -1.1]
gnss:
  interval_s: 1
  systems: "GEJC"
  troposphere: true
  ionosphere: true
  noise: true
  multipath: true
  code_sigma_m: 0.3
  phase_sigma_m: 0.0015
  doppler_sigma_hz: 0.05
  cn0_sigma_db: 0.5
  multipath_code_m: 1
  multipath_phase_m: 0.01
  multipath_time_s: 30
  slip_rate_per_hour: 0.5
  slip_lli_probability: 0.9
  elevation_mask_deg: 5
  tracking_threshold_dbhz: 26
  rover_clock: {initial_bias_s: -0.0003, initial_drift_s_s: 4e-08, h0: 2e-19, h_minus2: 2e-20}
  base_clock: {initial_bias_s: 0.00015, initial_drift_s_s: -2e-08, h0: 2e-19, h_minus2: 2e-20}
base_offset_enu_m: [2400, 1800, 15]
scene:
  profile: "urban"
  building_height_m: 18
  street_width_m: 20
  block_length_m: 120
  gap_length_m: 15
  nlos_probability: 0.4
  nlos_bias_min_m: 5
  nlos_bias_max_m: 40
  nlos_attenuation_db: 8
  foliage_elevation_deg: 0
  foliage_attenuation_db: 0
  outages_s: []
# Drawn by the run (not read back): IMU turn-on biases and scale factors.
drawn:
  gyro_turn_on_bias_rad_s: [0.0003962869382547456, 0.0018024356870000081, -0.001193180157151687]
  accel_turn_on_bias_m_s2: [-0.0748549336323126, 0.0361163665982103, 0.006864977072097452]
  gyro_scale: [-0, -0, 0]
  accel_scale: [-0, -0, 0]
  gyro_bias_at_end_rad_s: [0.0004130275751121675, 0.0018197804613836741, -0.001174089612665512]
  accel_bias_at_end_m_s2: [-0.07494158755544683, 0.036742083276235196, 0.006629058521058719]
