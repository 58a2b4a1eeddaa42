#!/usr/bin/env bash
# Builds every libFuzzer target with clang-14 (ASan+UBSan) in its own build
# folder and runs each for a bounded time. Fails when a target finds a crash,
# a sanitizer report or a broken invariant; the reproducer is kept in
# <build>/artifacts/<target>/ (turn it into a regression test).
#
# Environment:
#   FUZZ_SECONDS          time per target in seconds (default 60)
#   FUZZ_SEED             libFuzzer's random seed (default 1, so that CI explores the same
#                         inputs each run; 0 lets libFuzzer pick one)
#   FUZZ_JOBS             targets run at once (default: the number of cores)
#   FUZZ_MAX_LEN          largest input libFuzzer generates (default 16384)
#   FUZZ_BUILD_DIR        build folder (default <repo>/build/fuzz)
#   GICI_SHARED_DATA_DIR  real data read for the seed corpus (default <repo>/../shared/data)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${FUZZ_BUILD_DIR:-${root}/build/fuzz}"
data="${GICI_SHARED_DATA_DIR:-${root}/../shared/data}"
seconds="${FUZZ_SECONDS:-60}"
max_len="${FUZZ_MAX_LEN:-16384}"
fuzz_seed="${FUZZ_SEED:-1}"
targets=(oem4_framer_fuzz oem4_logs_fuzz rtcm3_framer_fuzz rtcm3_decoder_fuzz rinex_obs_fuzz rinex_nav_fuzz crinex_fuzz products_sp3_fuzz products_clock_fuzz products_antex_fuzz products_sinex_fuzz products_bias_sinex_fuzz solution_pos_fuzz solution_nmea_fuzz ntrip_response_fuzz ubx_decoder_fuzz pos_config_fuzz ambiguity_fuzz cycle_slip_fuzz imu_log_fuzz bmi088_fifo_fuzz imu_gici_csv_fuzz scenario_yaml_fuzz nav_export_fuzz replay_manifest_fuzz camera_times_fuzz camera_features_fuzz)

export CC=clang-14 CXX=clang++-14
# -Wno-unknown-warning-option: the project's GCC warning -Wshadow=local is unknown to clang.
cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_CXX_FLAGS=-Wno-unknown-warning-option \
  -DGICI_BUILD_FUZZERS=ON -DGICI_BUILD_BENCHMARKS=OFF -DGICI_SHARED_DATA_DIR="${data}" >/dev/null
cmake --build "${build}" --target "${targets[@]}" -j "$(nproc)"

# run_target <name>: one bounded fuzzing run; its summary (or failure) goes to <log>.summary.
run_target() {
  local target="$1"
  local binary="${build}/test/fuzz/${target}"
  local seeds="${build}/test/fuzz/seeds/${target}"
  local slices="${build}/fuzz/slices/${target}"
  local corpus="${build}/fuzz/corpus/${target}"
  local artifacts="${build}/artifacts/${target}"
  local log="${build}/fuzz/${target}.log"
  mkdir -p "${slices}" "${corpus}" "${artifacts}"
  # Whole captures are longer than max_len; 4 KiB slices of them seed the middle too.
  find "${slices}" -type f -delete
  for seed in "${seeds}"/*; do
    [ -f "${seed}" ] && split -b 4096 -d -a 3 "${seed}" "${slices}/$(basename "${seed}")."
  done
  local files; files=$(find "${seeds}" "${slices}" -type f | wc -l)
  if ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1" \
     "${binary}" -seed="${fuzz_seed}" -max_total_time="${seconds}" -max_len="${max_len}" -timeout=10 \
       -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="${artifacts}/" \
       "${corpus}" "${seeds}" "${slices}" >"${log}" 2>&1; then
    { echo "=== ${target}: ${seconds} s, seeds ${files} files"
      grep -E "^stat::number_of_executed_units|^#[0-9]+.*DONE" "${log}" | tail -2 || true
    } >"${log}.summary"
  else
    { echo "=== ${target}: FAILED (log ${log}; reproducers in ${artifacts}/)"
      tail -40 "${log}"
    } >"${log}.summary"
    return 1
  fi
}

# One target per core at a time; the summaries are printed in the order of the list.
jobs_max="${FUZZ_JOBS:-$(nproc)}"
mkdir -p "${build}/fuzz"
declare -A pid_of
for target in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "${jobs_max}" ]; do wait -n || true; done
  rm -f "${build}/fuzz/${target}.log.summary"
  run_target "${target}" &
  pid_of[${target}]=$!
done
status=0
for target in "${targets[@]}"; do
  if ! wait "${pid_of[${target}]}"; then
    status=1
    cat "${build}/fuzz/${target}.log.summary" >&2
  else
    cat "${build}/fuzz/${target}.log.summary"
  fi
done
exit "${status}"
