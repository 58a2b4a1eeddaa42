# gici-fw recording folder (docs/architecture.md, "Simulated HAL and replay")
obs: SEPT265G.21O
nav: [SEPT2650.21P, "other nav.rnx"]
nav: /abs/more.rnx   # the key may repeat
imu: imu_1934.csv
imu_format: gins
imu_tag: imu_1934.csv.tag
