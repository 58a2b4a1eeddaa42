# libFuzzer targets. Off by default; -DGICI_BUILD_FUZZERS=ON needs clang
# (CC=clang-14 CXX=clang++-14). test/fuzz/run_fuzzers.sh configures its own
# build folder, builds every target and runs each for a bounded time.
option(GICI_BUILD_FUZZERS "Build the libFuzzer targets in test/fuzz (clang only)" OFF)
if(NOT GICI_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR
    "GICI_BUILD_FUZZERS=ON needs clang with libFuzzer, but the C++ compiler is "
    "${CMAKE_CXX_COMPILER_ID} (${CMAKE_CXX_COMPILER}). Configure a separate build folder with "
    "CC=clang-14 CXX=clang++-14, or run test/fuzz/run_fuzzers.sh.")
endif()

set(GICI_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer)

# gici_fuzzer(<name> SOURCES ... DEPS ... SEEDS ...): a libFuzzer executable whose
# code under test is compiled into it (so it carries the coverage instrumentation)
# and a seed corpus folder <build>/test/fuzz/seeds/<name> filled at build time
# from the real data files named relative to GICI_SHARED_DATA_DIR (read in place,
# never copied into the source tree; missing files are skipped) and from the
# SEED_FILES of this folder (examples written for formats the data has no file of).
function(gici_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;INCLUDES;SEEDS;SEED_FILES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${GICI_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${GICI_FUZZ_FLAGS})
  target_include_directories(${name} PRIVATE ${ARG_INCLUDES}
                             ${CMAKE_SOURCE_DIR}/drivers/framing/include)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  gici_target_flags(${name})
  target_compile_options(${name} PRIVATE -Wshadow-uncaptured-local)  # clang's -Wshadow=local

  set(seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds/${name})
  set(copies "")
  foreach(seed ${ARG_SEEDS})
    list(APPEND copies COMMAND ${CMAKE_COMMAND} -DSOURCE=${GICI_SHARED_DATA_DIR}/${seed}
         -DDESTINATION=${seed_dir} -P ${CMAKE_CURRENT_SOURCE_DIR}/copy_seed.cmake)
  endforeach()
  foreach(file ${ARG_SEED_FILES})
    list(APPEND copies COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${file}
         ${seed_dir}/)
  endforeach()
  add_custom_target(${name}_seeds ${CMAKE_COMMAND} -E make_directory ${seed_dir} ${copies}
                    COMMENT "Seed corpus for ${name} from ${GICI_SHARED_DATA_DIR}")
  add_dependencies(${name} ${name}_seeds)
endfunction()

file(GLOB GICI_OEM4_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/tersus/src/oem4_*.cpp)
gici_fuzzer(oem4_framer_fuzz
  SOURCES oem4_framer_fuzz.cpp ${GICI_OEM4_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/tersus/include
  DEPS gici_core
  SEEDS streams/oemv_200911218.gps streams/oem3_20090410.gps)

file(GLOB GICI_RTCM3_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/rtcm3/src/*.cpp)
foreach(target rtcm3_framer_fuzz rtcm3_decoder_fuzz)
  gici_fuzzer(${target}
    SOURCES ${target}.cpp ${GICI_RTCM3_SOURCES}
    INCLUDES ${CMAKE_SOURCE_DIR}/drivers/rtcm3/include
    DEPS gici_core
    SEEDS streams/GMSD7_20121014.rtcm3
    # One epoch of SSR (1060 GPS + 1243 Galileo) as gici-ssr writes it from the ppp-esbc
    # products (no SSR stream exists in the shared data).
    SEED_FILES rtcm3_ssr_seed.rtcm3)
endforeach()

# RINEX / CRINEX readers. Seeds: the plain files, plus heads of the gzip files
# (rinex_seed_heads.sh) so that every seed starts with a header.
file(GLOB GICI_RINEX_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/rinex/src/*.cpp)
find_package(ZLIB REQUIRED)
set(rinex_obs_fuzz_seeds rtk-kamakura/3034265G.21O rtk-kamakura/SEPT265G.21O)
set(rinex_obs_fuzz_heads spp-nya1/NYA100NOR_S_20241240000_01D_30S_MO.rnx.gz
    spp-nya1/NYA100NOR_S_20241240000_01D_30S_MO.crx.gz
    ppp-esbc/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz)
set(rinex_nav_fuzz_seeds rtk-kamakura/SEPT2650.21P)
set(rinex_nav_fuzz_heads ppp-esbc/ESBC00DNK_R_20201770000_01D_MN.rnx.gz
    spp-nya1/NYA100NOR_S_20241240000_01D_GN.rnx.gz spp-nya1/NYA100NOR_S_20241240000_01D_EN.rnx.gz
    spp-nya1/NYA100NOR_S_20241240000_01D_CN.rnx.gz)
set(crinex_fuzz_seeds "")
set(crinex_fuzz_heads spp-nya1/NYA100NOR_S_20241240000_01D_30S_MO.crx.gz
    ppp-esbc/ESBC00DNK_R_20201770000_01D_30S_MO.crx.gz)
foreach(target rinex_obs_fuzz rinex_nav_fuzz crinex_fuzz)
  gici_fuzzer(${target}
    SOURCES ${target}.cpp ${GICI_RINEX_SOURCES}
    INCLUDES ${CMAKE_SOURCE_DIR}/drivers/rinex/include
    DEPS gici_core ZLIB::ZLIB
    SEEDS ${${target}_seeds})
  add_custom_target(${target}_heads
    sh ${CMAKE_CURRENT_SOURCE_DIR}/rinex_seed_heads.sh ${GICI_SHARED_DATA_DIR}
       ${CMAKE_CURRENT_BINARY_DIR}/seeds/${target} ${${target}_heads}
    COMMENT "Seed heads for ${target}")
  add_dependencies(${target}_heads ${target}_seeds)
  add_dependencies(${target} ${target}_heads)
endforeach()

gici_fuzzer(oem4_logs_fuzz
  SOURCES oem4_logs_fuzz.cpp ${GICI_OEM4_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/tersus/include
  DEPS gici_core
  SEEDS streams/oemv_200911218.gps streams/oem3_20090410.gps)

# Precise product readers (SP3, RINEX clock, ANTEX, SINEX, Bias-SINEX) fed from
# memory. Seeds: slices of the real files (products_seed_slices.sh: heads,
# head + tail, a small gzip) and, for Bias-SINEX (no real file in the data),
# the record layout sample products_bias_seed.bia.
file(GLOB GICI_PRODUCTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/products/src/*.cpp)
find_package(ZLIB REQUIRED)
set(products_sp3_fuzz_files ppp-esbc/GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz
    ppp-esbc/GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz)
set(products_clock_fuzz_files ppp-esbc/GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz)
set(products_antex_fuzz_files ppp-esbc/sat_rcv_igs05subset_2020177.atx
    ppp-esbc/sat_rcv_igs05subset_GR_2020177.atx rtk-kamakura/rcv_ant_rtk.atx)
set(products_sinex_fuzz_files truth/igs20P2131_wocov.snx truth/igs10P1565_wocov.snx
    truth/JAX0MGXFIN_20202440000_01D_000_SOL.SNX)
set(products_bias_sinex_fuzz_files "")
foreach(target products_sp3_fuzz products_clock_fuzz products_antex_fuzz products_sinex_fuzz
               products_bias_sinex_fuzz)
  gici_fuzzer(${target}
    SOURCES ${target}.cpp ${GICI_PRODUCTS_SOURCES} ${CMAKE_SOURCE_DIR}/drivers/rinex/src/text_source.cpp
            ${CMAKE_SOURCE_DIR}/drivers/rinex/src/fixed_fields.cpp
            ${CMAKE_SOURCE_DIR}/core/src/precise_products.cpp
            ${CMAKE_SOURCE_DIR}/core/src/antenna_model.cpp
            ${CMAKE_SOURCE_DIR}/core/src/signal_biases.cpp
    INCLUDES ${CMAKE_SOURCE_DIR}/drivers/products/include ${CMAKE_SOURCE_DIR}/drivers/rinex/include
    DEPS gici_core ZLIB::ZLIB)
  add_custom_target(${target}_slices
    sh ${CMAKE_CURRENT_SOURCE_DIR}/products_seed_slices.sh ${GICI_SHARED_DATA_DIR}
       ${CMAKE_CURRENT_BINARY_DIR}/seeds/${target} ${${target}_files}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/products_bias_seed.bia
            ${CMAKE_CURRENT_BINARY_DIR}/seeds/${target}/
    COMMENT "Seed slices for ${target}")
  add_dependencies(${target}_slices ${target}_seeds)
  add_dependencies(${target} ${target}_slices)
endforeach()

# Solution formats: the RTKLIB .pos reader (seeds: the RTKLIB-written
# solutions) and the NMEA parser (seeds: u-blox captures, whose NMEA
# sentences sit between binary frames).
file(GLOB GICI_SOLUTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/solution/src/*.cpp)
gici_fuzzer(solution_pos_fuzz
  SOURCES solution_pos_fuzz.cpp ${GICI_SOLUTION_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/solution/include
  DEPS gici_core
  SEEDS rtk-kamakura/reference_rtklib_fwdbwd_fixhold.pos gins-drive/gnss_1934_sf.pos)
gici_fuzzer(solution_nmea_fuzz
  SOURCES solution_nmea_fuzz.cpp ${GICI_SOLUTION_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/solution/include
  DEPS gici_core
  SEEDS streams/ubx_20080526.ubx gins-walk/gnss_1730.ubx)

# NTRIP reply parser. Seeds: caster replies around the head of the real RTCM 3
# capture (ntrip_seeds.sh).
gici_fuzzer(ntrip_response_fuzz
  SOURCES ntrip_response_fuzz.cpp ${CMAKE_SOURCE_DIR}/drivers/ntrip/src/protocol.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/ntrip/include
  DEPS gici_core)
add_custom_target(ntrip_response_fuzz_replies
  sh ${CMAKE_CURRENT_SOURCE_DIR}/ntrip_seeds.sh ${GICI_SHARED_DATA_DIR}
     ${CMAKE_CURRENT_BINARY_DIR}/seeds/ntrip_response_fuzz
  COMMENT "Seed replies for ntrip_response_fuzz")
add_dependencies(ntrip_response_fuzz_replies ntrip_response_fuzz_seeds)
add_dependencies(ntrip_response_fuzz ntrip_response_fuzz_replies)

# u-blox UBX framer + decoder (the GPS LNAV subframes go through the OEM4 LNAV decoder).
file(GLOB GICI_UBX_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/ubx/src/*.cpp)
gici_fuzzer(ubx_decoder_fuzz
  SOURCES ubx_decoder_fuzz.cpp ${GICI_UBX_SOURCES} ${GICI_OEM4_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/ubx/include ${CMAKE_SOURCE_DIR}/drivers/tersus/include
  DEPS gici_core
  SEEDS gins-walk/gnss_1730.ubx streams/ubx_20080526.ubx)
add_custom_target(ubx_decoder_fuzz_records
  python3 ${CMAKE_CURRENT_SOURCE_DIR}/ubx_seed_records.py ${GICI_SHARED_DATA_DIR}
     ${CMAKE_CURRENT_BINARY_DIR}/seeds/ubx_decoder_fuzz gins-walk/gnss_1730.ubx
     streams/ubx_20080526.ubx
  COMMENT "Record-mode seeds for ubx_decoder_fuzz")
add_dependencies(ubx_decoder_fuzz_records ubx_decoder_fuzz_seeds)
add_dependencies(ubx_decoder_fuzz ubx_decoder_fuzz_records)

# gici-pos job files (YAML). No job file exists in the shared data: the seed
# is the documented key set, test/fuzz/pos_config_seed.yaml.
gici_fuzzer(pos_config_fuzz
  SOURCES pos_config_fuzz.cpp ${CMAKE_SOURCE_DIR}/tools/pos/pos_config.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/tools/pos ${CMAKE_SOURCE_DIR}/estimator/gnss/include
           ${CMAKE_SOURCE_DIR}/estimator/graph/include
           ${CMAKE_SOURCE_DIR}/drivers/solution/include
  DEPS gici_core
  SEED_FILES pos_config_seed.yaml)

# Ambiguity resolution (no decoder: the input is the float problem itself,
# see ambiguity_fuzz.cpp; seeds from ambiguity_seeds.py) and the cycle-slip
# detector fed by the RINEX reader (seeds: the rtk-kamakura files).
gici_fuzzer(ambiguity_fuzz
  SOURCES ambiguity_fuzz.cpp ${CMAKE_SOURCE_DIR}/estimator/gnss/src/lambda.cpp
          ${CMAKE_SOURCE_DIR}/estimator/gnss/src/ambiguity.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/estimator/gnss/include
  DEPS gici_core)
add_custom_command(TARGET ambiguity_fuzz_seeds POST_BUILD
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/ambiguity_seeds.py
          ${CMAKE_CURRENT_BINARY_DIR}/seeds/ambiguity_fuzz)
gici_fuzzer(cycle_slip_fuzz
  SOURCES cycle_slip_fuzz.cpp ${CMAKE_SOURCE_DIR}/estimator/gnss/src/cycle_slip.cpp
          ${GICI_RINEX_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/estimator/gnss/include ${CMAKE_SOURCE_DIR}/drivers/rinex/include
  DEPS gici_core ZLIB::ZLIB
  SEEDS rtk-kamakura/3034265G.21O rtk-kamakura/SEPT265G.21O)

file(GLOB GICI_IMU_LOG_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/drivers/imu_log/src/*.cpp)
gici_fuzzer(imu_log_fuzz
  SOURCES imu_log_fuzz.cpp ${GICI_IMU_LOG_SOURCES}
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/imu_log/include
  DEPS gici_core
  SEEDS gins-walk/imu_1730.csv.tag gins-drive/imu_1934.csv.tag gins-walk/imu_1730.csv)

# BMI088 FIFO frame parsers (no capture of the chip's FIFO exists: the seeds are
# bursts built by bmi088_seeds.py from the real IMU samples of gins-walk and gins-drive).
gici_fuzzer(bmi088_fifo_fuzz
  SOURCES bmi088_fifo_fuzz.cpp ${CMAKE_SOURCE_DIR}/drivers/bmi088/src/fifo.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/bmi088/include
  DEPS gici_core)
add_custom_command(TARGET bmi088_fifo_fuzz_seeds POST_BUILD
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bmi088_seeds.py ${GICI_SHARED_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/seeds/bmi088_fifo_fuzz gins-walk/imu_1730.csv
          gins-drive/imu_1934.csv)

# The gici IMU CSV (gici-sim's imu.csv). No such file exists in the shared
# data: the seed is the head of a gici-sim run, test/fuzz/imu_gici_csv_seed.csv,
# plus the gins logger's CSV (another layout) for the error paths.
gici_fuzzer(imu_gici_csv_fuzz
  SOURCES imu_gici_csv_fuzz.cpp ${CMAKE_SOURCE_DIR}/drivers/imu_log/src/gici_csv.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/imu_log/include
  DEPS gici_core
  SEEDS gins-walk/imu_1730.csv
  SEED_FILES imu_gici_csv_seed.csv)

# gici-sim scenario files (YAML). No scenario file exists in the shared data:
# the seed is the default scenario as gici-sim writes it, test/fuzz/scenario_seed.yaml.
gici_fuzzer(scenario_yaml_fuzz
  SOURCES scenario_yaml_fuzz.cpp ${CMAKE_SOURCE_DIR}/host/sim/scenario/src/scenario_yaml.cpp
          ${CMAKE_SOURCE_DIR}/host/sim/scenario/src/scene.cpp
          ${CMAKE_SOURCE_DIR}/host/sim/scenario/src/defaults.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/host/sim/scenario/include ${CMAKE_SOURCE_DIR}/estimator/ins/include
           ${CMAKE_SOURCE_DIR}/estimator/gnss/include ${CMAKE_SOURCE_DIR}/estimator/vision/include
  DEPS gici_core
  SEED_FILES scenario_seed.yaml)

# IMU-rate export decoders: the binary navigation record and the CAN frames
# (drivers/nav_export). No capture of either exists: the seeds are records and
# frames built by nav_export_seeds.py from the real solution file of gins-drive.
gici_fuzzer(nav_export_fuzz
  SOURCES nav_export_fuzz.cpp ${CMAKE_SOURCE_DIR}/drivers/nav_export/src/nav_record.cpp
          ${CMAKE_SOURCE_DIR}/drivers/nav_export/src/nav_can.cpp
          ${CMAKE_SOURCE_DIR}/drivers/tersus/src/oem4_crc.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/drivers/nav_export/include ${CMAKE_SOURCE_DIR}/drivers/tersus/include
           ${CMAKE_SOURCE_DIR}/hal/include
  DEPS gici_core)
add_custom_command(TARGET nav_export_fuzz_seeds POST_BUILD
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/nav_export_seeds.py ${GICI_SHARED_DATA_DIR}
          ${CMAKE_CURRENT_BINARY_DIR}/seeds/nav_export_fuzz gins-drive/gnss_1934_sf.pos)

# A recording folder's camera stream (camera.csv, written by gici-sim --camera-rate). No
# camera.csv exists in the shared data: the seed is a documented example,
# test/fuzz/camera_times_seed.csv.
gici_fuzzer(camera_times_fuzz
  SOURCES camera_times_fuzz.cpp ${CMAKE_SOURCE_DIR}/host/replay/src/camera_replay.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/host/replay/include
  DEPS gici_core
  SEED_FILES camera_times_seed.csv)

# The simulated camera's feature list and landmark field (features.csv,
# landmarks.csv, written by gici-sim --landmarks). No such file exists in the
# shared data: the seeds are excerpts of gici-sim's output,
# test/fuzz/camera_features_seed.csv and camera_landmarks_seed.csv.
gici_fuzzer(camera_features_fuzz
  SOURCES camera_features_fuzz.cpp ${CMAKE_SOURCE_DIR}/host/sim/scenario/src/camera_files.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/host/sim/scenario/include
  DEPS gici_core
  SEED_FILES camera_features_seed.csv camera_landmarks_seed.csv)

# gici-fw recording folder manifests (replay.yaml). No manifest exists in the
# shared data: the seed is the documented key set, test/fuzz/replay_manifest_seed.yaml.
gici_fuzzer(replay_manifest_fuzz
  SOURCES replay_manifest_fuzz.cpp ${CMAKE_SOURCE_DIR}/host/replay/src/replay_manifest.cpp
  INCLUDES ${CMAKE_SOURCE_DIR}/host/replay/include
  DEPS gici_core
  SEED_FILES replay_manifest_seed.yaml)
