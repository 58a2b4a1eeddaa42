# gici-fw recording folder (docs/architecture.md, "Simulated HAL and replay")
obs: SEPT265G.21O
nav: [SEPT2650.21P, "other nav.rnx"]
nav: /abs/more.rnx   # the key may repeat
imu: imu_1934.csv
imu_format: gins
imu_tag: imu_1934.csv.tag
faults:
  - gnss_outage: {from: 120, to: 150}
  - satellite_bias: {sat: G15, metres: 30, from: 120, to: 240}
  - uart_garbage: {at: 100, bytes: 300, seed: 3}
  - uart_drop: {at: 140, bytes: 500}
  - pps_loss: {from: 100, to: 160}
  - clock_step: {at: 100, ns: 50000}
  - imu_stuck_axis: {die: gyro, axis: z, from: 100, to: 110}
  - imu_fifo_overflow: {at: 100, pause_s: 2.5}
  - imu_saturation: {die: accel, axis: x, from: 100, to: 100.25, value: -300}
  - camera_drop: {from: 120, to: 140, probability: 0.5, seed: 7}
  - late_messages: {at: 100, duration: 30, min_ms: 50, max_ms: 2500, seed: 5}
  - position_jump: {at: 120, east: 20, north: 0, up: 0}
