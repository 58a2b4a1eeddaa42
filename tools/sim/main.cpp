// gici-sim: writes a simulated scenario (truth trajectory, IMU, GNSS rover
// and base observations of the real satellites of a navigation file) into a
// folder, in the formats every gici tool reads (host/sim/scenario).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "gici/scenario/scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "gici-sim: simulates a car drive with an IMU and a GNSS rover and base receiving the real "
      "satellites of a navigation file; writes rover.obs, base.obs, nav.rnx (RINEX 3.04), "
      "imu.csv, truth.pos, truth.csv, scenario.yaml (with a camera: camera.csv and replay.yaml) "
      "and the precise products of the simulated "
      "orbits and clocks (sim.sp3, sim.clk) into the output folder. The same "
      "scenario and seed give identical files."};
  std::string config_path;
  std::string out_dir = "sim-out";
  std::string nav;
  std::string scene;
  std::vector<double> outages;
  std::uint64_t seed = 0;
  bool seed_given = false;
  double rate_hz = 0.0;
  double gnss_rate_hz = 0.0;
  double camera_rate_hz = -1.0;
  bool noise_free = false;
  bool quiet = false;
  bool print = false;
  app.add_option("-c,--config", config_path,
                 "scenario YAML (the keys of a written scenario.yaml; absent keys: defaults)");
  app.add_option("-o,--out", out_dir, "output folder (created)")->capture_default_str();
  app.add_option("--nav", nav, "RINEX navigation file of the satellites")
      ->default_str(GICI_DEFAULT_NAV);
  app.add_option("--scene", scene, "open-sky, tree-lined, urban or dense-urban");
  app.add_option("--outage", outages, "a full outage T0,T1 (s from the start); repeatable")
      ->delimiter(',')
      ->expected(2)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option_function<std::uint64_t>(
      "--seed",
      [&](std::uint64_t s) {
        seed = s;
        seed_given = true;
      },
      "random seed");
  app.add_option("--imu-rate", rate_hz, "IMU rate (Hz)");
  app.add_option("--gnss-rate", gnss_rate_hz, "GNSS observation rate: 1, 2, 5 or 10 Hz");
  app.add_option("--camera-rate", camera_rate_hz,
                 "camera frames (Hz, 1..40): camera.csv and replay.yaml for gici-fw; 0: none "
                 "(default)");
  bool landmarks = false;
  app.add_flag("--landmarks", landmarks,
               "with a camera: landmarks.csv and features.csv, and gici-fw renders the landmarks "
               "(camera.landmarks: true)");
  app.add_flag("--noise-free", noise_free,
               "no IMU errors, no GNSS noise, multipath or cycle slips (atmosphere kept)");
  app.add_flag("--print-config", print, "print the resolved scenario YAML and exit");
  app.add_flag("-q,--quiet", quiet, "no progress and no summary");
  CLI11_PARSE(app, argc, argv);

  auto config =
      config_path.empty()
          ? gici::Result<gici::scenario::ScenarioConfig>(gici::scenario::default_scenario())
          : gici::scenario::load_scenario_yaml(config_path);
  if (!config.ok()) {
    std::cerr << "gici-sim: " << config.error().message() << "\n";
    return 1;
  }
  if (!nav.empty() || config->nav_file.empty())
    config->nav_file = nav.empty() ? std::string(GICI_DEFAULT_NAV) : nav;
  if (!scene.empty()) {
    auto profile = gici::scenario::scene_profile(scene);
    if (!profile.ok()) {
      std::cerr << "gici-sim: --scene: " << profile.error().message() << "\n";
      return 1;
    }
    profile->outages = config->scene.outages;
    config->scene = *profile;
  }
  for (std::size_t i = 0; i + 1 < outages.size(); i += 2) {
    if (!(outages[i + 1] >= outages[i])) {
      std::cerr << "gici-sim: --outage " << outages[i] << "," << outages[i + 1]
                << ": T1 must not be before T0\n";
      return 1;
    }
    config->scene.outages.emplace_back(outages[i], outages[i + 1]);
  }
  if (seed_given)
    config->seed = seed;
  if (rate_hz > 0.0)
    config->trajectory.rate_hz = rate_hz;
  if (gnss_rate_hz != 0.0) {
    if (gnss_rate_hz != 1.0 && gnss_rate_hz != 2.0 && gnss_rate_hz != 5.0 && gnss_rate_hz != 10.0) {
      std::cerr << "gici-sim: --gnss-rate " << gnss_rate_hz << ": 1, 2, 5 or 10 Hz\n";
      return 1;
    }
    config->gnss_interval_s = 1.0 / gnss_rate_hz;
  }
  if (camera_rate_hz >= 0.0)
    config->camera_rate_hz = camera_rate_hz;
  if (landmarks)
    config->camera.landmarks = true;
  if (noise_free) {
    config->imu.enabled = false;
    config->gnss.noise = false;
    config->gnss.multipath = false;
    config->gnss.slip_rate_per_hour = 0.0;
  }
  if (print) {
    std::cout << gici::scenario::format_scenario_yaml(*config);
    return 0;
  }
  const bool show = !quiet && isatty(STDERR_FILENO) != 0;
  const auto progress = [&](double f) {
    if (show)
      std::fprintf(stderr, "\rgici-sim: %3.0f %%", 100.0 * f);
  };
  auto summary = gici::scenario::run_scenario(*config, out_dir, progress);
  if (show)
    std::fprintf(stderr, "\n");
  if (!summary.ok()) {
    std::cerr << "gici-sim: " << summary.error().message() << "\n";
    return 1;
  }
  if (!quiet) {
    double tracked = 0.0;
    double blocked = 0.0;
    double nlos = 0.0;
    for (const auto& c : summary->rover_counts) {
      tracked += c.tracked;
      blocked += c.blocked;
      nlos += c.nlos;
    }
    const double n = summary->rover_counts.empty() ? 1.0 : summary->rover_counts.size();
    std::fprintf(
        stderr,
        "gici-sim: %s: %.0f s, %llu IMU samples, %llu rover and %llu base epochs, %llu "
        "ephemerides; rover per epoch: %.1f satellites tracked, %.1f blocked, %.1f "
        "NLOS (scene %s, seed %llu)\n",
        out_dir.c_str(), summary->duration_s, static_cast<unsigned long long>(summary->imu_samples),
        static_cast<unsigned long long>(summary->rover_epochs),
        static_cast<unsigned long long>(summary->base_epochs),
        static_cast<unsigned long long>(summary->ephemerides), tracked / n, blocked / n, nlos / n,
        config->scene.name.c_str(), static_cast<unsigned long long>(config->seed));
  }
  return 0;
}
