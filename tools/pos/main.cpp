// gici-pos: post-process GNSS observation files.
//
//   gici-pos --mode spp -o out.pos ROVER.rnx NAV.rnx [NAV...]
//   gici-pos --mode rtd [--base-position X,Y,Z] -o out.pos ROVER.rnx BASE.rnx NAV.rnx
//   gici-pos --mode rtk [--static] [--base-position X,Y,Z] -o out.pos ROVER.rnx BASE.rnx NAV.rnx
//   gici-pos --mode ppp [--static] --sp3 SP3 --clk CLK --antex ATX [--bias BSX] -o out.pos ROVER
//   NAV gici-pos --mode ppp-tc --imu IMU.csv --ssr SSR.rtcm3 --antex ATX -o out.pos ROVER NAV
//   gici-pos --mode lc --imu IMU.csv --gnss-solution GNSS.pos -o out.pos [--outages ...]
//            [--features features.csv --camera scenario.yaml]   (SRR: with the camera)
//   gici-pos -c job.yaml [overriding options] [INPUTS...]
//
// Inputs are RINEX 2/3/4 observation and navigation files or CRINEX, plain or
// gzip, in any order (their kind is read from their first line). Output: an
// RTKLIB-style .pos file (or NMEA, TUM), a progress bar on a terminal and a
// summary on stdout.
//
// Exit status: 0 done, 1 a run-time failure (unreadable or malformed input,
// output not writable), 2 a usage error (incl. a bad configuration file).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "gici/core/config_yaml.hpp"
#include "gici/core/constants.hpp"
#include "lc_pipeline.hpp"
#include "pos_config.hpp"
#include "pos_pipeline.hpp"

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

int usage_error(std::string_view message) {
  std::fprintf(stderr, "gici-pos: error: %.*s\n", static_cast<int>(message.size()), message.data());
  return kExitUsage;
}

// The -c / --config file, found before the real parse so that its values
// become the defaults the command line overrides.
const char* find_config(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--") == 0)
      break;
    if ((std::strcmp(argv[i], "-c") == 0 || std::strcmp(argv[i], "--config") == 0) && i + 1 < argc)
      return argv[i + 1];
    if (std::strncmp(argv[i], "--config=", 9) == 0)
      return argv[i] + 9;
  }
  return nullptr;
}

// --mode lc: its own inputs (an IMU log and a GNSS solution file).
struct LcArgs {
  std::string imu, imu_tag, gnss, tum;
  std::string mounting = "0,0,0";
  std::string lever_arm = "0,0,0";
  std::string time_offset = "auto";
  std::string outages;
  bool no_velocity = false;
  int window = 10;
  double position_sigma_floor_m = 0.02;
  double outlier_chi = 0.0;
  bool nhc = false;
  bool zupt = false;
  double heading_min_speed_m_s = 3.0;
  std::string rest_thresholds = "0.2,3.44";
  std::string imu_noise;
  std::string features, camera;
  int camera_landmarks = 150;
  int camera_features = 200;
};

void add_lc_options(CLI::App& app, LcArgs& lc) {
  const char* group = "Loose coupling (--mode lc)";
  app.add_option("--imu", lc.imu,
                 "lc: IMU log: a gins text log (ax,ay,az in g, gx,gy,gz in deg/s, t ms counter; "
                 "with its .tag) or a gici IMU CSV (GPS-stamped, m/s^2, rad/s, body FRD)")
      ->group(group);
  app.add_option("--imu-tag", lc.imu_tag,
                 "lc: RTKLIB time-tag file of the IMU log (default: the log's name + .tag)")
      ->group(group);
  app.add_option("--gnss-solution", lc.gnss,
                 "lc: GNSS solution file (RTKLIB .pos; velocities used when present)")
      ->group(group);
  app.add_option("--imu-mounting", lc.mounting,
                 "lc: roll,pitch,yaw (deg) of the rotation C from the IMU's axes to the body "
                 "frame (forward-right-down): body = Rz(yaw) Ry(pitch) Rx(roll) raw")
      ->group(group)
      ->capture_default_str();
  app.add_option("--lever-arm", lc.lever_arm,
                 "lc: antenna position relative to the IMU in the body frame, forward,right,down "
                 "(m)")
      ->group(group)
      ->capture_default_str();
  app.add_option("--imu-time-offset", lc.time_offset,
                 "lc: seconds added to the IMU stamps (true time = stamp + offset), or auto: "
                 "estimated from the turns of the drive for a counter-stamped log, 0 for a "
                 "GPS-stamped gici IMU CSV")
      ->group(group)
      ->capture_default_str();
  app.add_option("--outages", lc.outages,
                 "lc: GNSS withheld in these windows, FROM:TO seconds after the first GNSS "
                 "epoch, comma-separated; the summary gives the error at the end of each")
      ->group(group);
  app.add_flag("--no-gnss-velocity", lc.no_velocity,
               "lc: use the GNSS positions only (no velocity factors)")
      ->group(group);
  app.add_option("--lc-window", lc.window, "lc: states in the sliding window")
      ->check(CLI::Range(2, 200))
      ->group(group)
      ->capture_default_str();
  app.add_option("--gnss-sigma-floor", lc.position_sigma_floor_m,
                 "lc: smallest standard deviation given to a GNSS position (m)")
      ->check(CLI::Range(0.001, 100.0))
      ->group(group)
      ->capture_default_str();
  app.add_option("--gnss-outlier-chi", lc.outlier_chi,
                 "lc: a GNSS position or velocity whose whitened residual norm exceeds this is "
                 "left out (0: never)")
      ->check(CLI::Range(0.0, 1e6))
      ->group(group)
      ->capture_default_str();
  app.add_option("--imu-noise", lc.imu_noise,
                 "lc: gyro noise (deg/s/sqrt(Hz)), accelerometer noise (ug/sqrt(Hz)), gyro bias "
                 "random walk (deg/s/sqrt(s)), accelerometer bias random walk (ug/sqrt(s)); "
                 "default: BMI088 data-sheet noise with assumed random walks (imu_model.hpp)")
      ->group(group);
  app.add_flag("--nhc", lc.nhc,
               "lc: non-holonomic constraint at every state (a car: no sideways or vertical "
               "velocity in the body frame; needs --imu-mounting on the car's axes)")
      ->group(group);
  app.add_flag("--zupt", lc.zupt,
               "lc: zero velocity and zero angular rate at states where the IMU is at rest (its "
               "scatter over the last second below the alignment thresholds)")
      ->group(group);
  app.add_option("--heading-min-speed", lc.heading_min_speed_m_s,
                 "lc: horizontal GNSS speed (m/s) from which the heading is set, the body's "
                 "forward axis turned onto the velocity (a pedestrian: about 0.8)")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str()
      ->group(group);
  app.add_option("--rest-thresholds", lc.rest_thresholds,
                 "lc: largest accelerometer (m/s^2) and gyro (deg/s) standard deviations of a "
                 "window still taken as rest, for the static alignment and --zupt (a handheld "
                 "device trembles: about 0.4,3.44)")
      ->capture_default_str()
      ->group(group);
  app.add_option("--tum", lc.tum, "lc: also write the trajectory with attitude as TUM")
      ->group(group);
  app.add_option(
         "--features", lc.features,
         "lc, spp-tc: the camera's feature list (features.csv: frame stamps in GPS time, "
         "feature ids, normalised undistorted x, y); with --camera: the visual window (SRR)")
      ->group(group);
  app.add_option("--camera", lc.camera,
                 "lc, spp-tc: the camera's YAML (a gici-sim scenario.yaml or a file with its "
                 "camera: section: intrinsics fx fy, mount r_bc p_bc_m, td_s, pixel_sigma_px)")
      ->group(group);
  app.add_option("--camera-landmarks", lc.camera_landmarks,
                 "lc, spp-tc with a camera: landmarks held in the window at once")
      ->capture_default_str()
      ->check(CLI::Range(8, 2000))
      ->group(group);
  app.add_option("--camera-features", lc.camera_features,
                 "lc, spp-tc with a camera: features used per frame (the rest counted, left out)")
      ->capture_default_str()
      ->check(CLI::Range(8, 2000))
      ->group(group);
}

gici::Result<Eigen::Vector3d> parse_triplet(const std::string& text, const char* option) {
  const std::vector<std::string> parts = gici::pos::split_list(text);
  Eigen::Vector3d v;
  if (parts.size() != 3)
    return gici::make_error(gici::Errc::kInvalidArgument, "{} '{}': expected three numbers A,B,C",
                            option, text);
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    v(i) = std::strtod(parts[static_cast<std::size_t>(i)].c_str(), &end);
    if (*end != '\0' || !std::isfinite(v(i)))
      return gici::make_error(gici::Errc::kInvalidArgument, "{} '{}': '{}' is not a number", option,
                              text, parts[static_cast<std::size_t>(i)]);
  }
  return v;
}

// The product files of the command line (they replace the configuration file's).
struct ProductFiles {
  std::vector<std::string> sp3;
  std::vector<std::string> clk;
  std::vector<std::string> antex;
  std::vector<std::string> ssr;
  std::vector<std::string> bias;
};

// The one place the product files reach the options, for every mode (ppp
// and ppp-tc run the same PPP pipeline, pos::run).
void apply_products(const ProductFiles& files, gici::pos::PosOptions& options) {
  if (!files.sp3.empty())
    options.sp3 = files.sp3;
  if (!files.clk.empty())
    options.clock = files.clk;
  if (!files.antex.empty())
    options.antex = files.antex;
  if (!files.ssr.empty())
    options.ssr = files.ssr;
  if (!files.bias.empty())
    options.bias = files.bias;
}

int run_lc_mode(const LcArgs& lc, const gici::pos::PosArgs& args,
                const std::vector<std::string>& inputs, const ProductFiles& products) {
  gici::pos::LcOptions o;
  const bool tight = args.mode == "spp-tc" || args.mode == "rtk-tc" || args.mode == "rtd-tc" ||
                     args.mode == "ppp-tc";
  if (tight) {
    if (lc.imu.empty())
      return usage_error("--mode " + args.mode + " needs --imu FILE");
    gici::pos::PosArgs spp_args = args;
    spp_args.mode = args.mode == "rtk-tc" || args.mode == "rtd-tc" ? "rtk"
                    : args.mode == "ppp-tc"                        ? "ppp"
                                                                   : "spp";
    auto spp = gici::pos::to_options(spp_args);
    if (!spp.ok())
      return usage_error(spp.error().message());
    o.spp = *spp;
    if (args.mode == "rtd-tc")
      o.spp.rtk.use_phase = false;  // the RTK graph on DD code and Doppler alone
    if (!inputs.empty())
      o.spp.inputs = inputs;
    apply_products(products, o.spp);
    if (o.spp.inputs.empty())
      return usage_error("--mode " + args.mode + " needs the observation and navigation files");
    o.coupling = args.mode == "rtk-tc" || args.mode == "rtd-tc" ? gici::pos::Coupling::kRtkTight
                 : args.mode == "ppp-tc"                        ? gici::pos::Coupling::kPppTight
                                                                : gici::pos::Coupling::kSppTight;
    o.lc.tight_coupling = true;
  } else if (lc.imu.empty() || lc.gnss.empty()) {
    return usage_error("--mode lc needs --imu FILE and --gnss-solution FILE");
  }
  if (args.output.empty())
    return usage_error("no output file: give -o FILE");
  o.imu = lc.imu;
  o.imu_tag = lc.imu_tag;
  o.gnss = lc.gnss;
  o.output = args.output;
  o.tum = lc.tum;
  o.features = lc.features;
  o.camera = lc.camera;
  o.visual.max_landmarks = lc.camera_landmarks;
  o.visual.max_features_per_frame = lc.camera_features;
  auto mounting = parse_triplet(lc.mounting, "--imu-mounting");
  if (!mounting)
    return usage_error(mounting.error().message());
  o.mounting_rpy_deg = *mounting;
  auto lever = parse_triplet(lc.lever_arm, "--lever-arm");
  if (!lever)
    return usage_error(lever.error().message());
  o.lc.lever_arm_body_m = *lever;
  if (lc.time_offset != "auto") {
    char* end = nullptr;
    const double v = std::strtod(lc.time_offset.c_str(), &end);
    if (lc.time_offset.empty() || *end != '\0' || !std::isfinite(v) || std::abs(v) > 10.0)
      return usage_error("--imu-time-offset '" + lc.time_offset +
                         "': a number of seconds (|offset| <= 10) or auto");
    o.imu_time_offset_s = v;
  }
  auto outages = gici::pos::parse_outages(lc.outages);
  if (!outages)
    return usage_error(outages.error().message());
  o.outages = *outages;
  o.lc.use_velocity = !lc.no_velocity;
  o.lc.window_size = lc.window;
  o.lc.position_sigma_floor_m = lc.position_sigma_floor_m;
  if (!lc.imu_noise.empty()) {
    const std::vector<std::string> parts = gici::pos::split_list(lc.imu_noise);
    double v[4];
    bool ok = parts.size() == 4;
    for (std::size_t i = 0; ok && i < 4; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(parts[i].c_str(), &end);
      ok = *end == '\0' && v[i] > 0.0 && std::isfinite(v[i]);
    }
    if (!ok)
      return usage_error("--imu-noise '" + lc.imu_noise + "': expected four positive numbers");
    constexpr double kG = 9.80665;
    o.lc.preintegration.noise.gyro_noise_density = v[0] * gici::kDegToRad;
    o.lc.preintegration.noise.accel_noise_density = v[1] * 1e-6 * kG;
    o.lc.preintegration.noise.gyro_bias_random_walk = v[2] * gici::kDegToRad;
    o.lc.preintegration.noise.accel_bias_random_walk = v[3] * 1e-6 * kG;
  }
  o.lc.position_outlier_chi = lc.outlier_chi;
  o.lc.non_holonomic = lc.nhc;
  o.lc.zero_velocity = lc.zupt;
  o.lc.heading_min_speed_m_s = lc.heading_min_speed_m_s;
  {
    const std::vector<std::string> parts = gici::pos::split_list(lc.rest_thresholds);
    double v[2] = {0.0, 0.0};
    bool ok = parts.size() == 2;
    for (std::size_t i = 0; ok && i < 2; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(parts[i].c_str(), &end);
      ok = *end == '\0' && std::isfinite(v[i]) && v[i] > 0.0;
    }
    if (!ok)
      return usage_error("--rest-thresholds '" + lc.rest_thresholds +
                         "': expected two positive numbers ACC,GYRO");
    o.lc.alignment.max_accel_std_m_s2 = v[0];
    o.lc.alignment.max_gyro_std_rad_s = v[1] * gici::kDegToRad;
  }
  o.lc.velocity_outlier_chi = o.lc.position_outlier_chi;
  o.format.coordinates = args.coordinates == "xyz" ? gici::solution::PosCoordinates::kXyz
                                                   : gici::solution::PosCoordinates::kLlh;
  o.format.time_format = args.time_format == "week" ? gici::solution::PosTimeFormat::kWeekTow
                                                    : gici::solution::PosTimeFormat::kCalendar;
  auto summary = gici::pos::run_lc(o);
  if (!summary.ok()) {
    std::fprintf(stderr, "gici-pos: error: %.*s\n",
                 static_cast<int>(summary.error().message().size()),
                 summary.error().message().data());
    return kExitFailure;
  }
  if (!args.quiet)
    std::fputs(gici::pos::format_lc_summary(*summary, o).c_str(), stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gici::pos::PosArgs args;
  const char* config_path = find_config(argc, argv);
  if (config_path != nullptr) {
    const gici::Status loaded = gici::config::load_file(config_path, args);
    if (!loaded.ok())
      return usage_error(loaded.error().message());
  }

  CLI::App app{
      "gici-pos: post-process GNSS observations with the gici-fw estimators.\n"
      "Inputs: RINEX 2.11/3.0x/4.0x observation (or CRINEX) and navigation files, plain or\n"
      "gzip, in any order; the first observation file is the rover. With -c, the YAML file's\n"
      "keys (the long option names) set the defaults shown here; the command line overrides\n"
      "them."};
  std::string config_ignored;
  app.add_option("-c,--config", config_ignored,
                 "YAML file of settings: one key per long option (docs/configuration.md); "
                 "unknown keys are errors");
  app.add_option(
         "--mode", args.mode,
         "Estimator: spp (single point positioning), rtd (code differential against a "
         "base: the second observation file), rtk (carrier-phase differential with "
         "ambiguity resolution against the base) or lc (GNSS/INS loose coupling of an "
         "IMU log with a GNSS solution file; options below) or spp-tc (GNSS/INS tight "
         "coupling of the IMU log with the pseudoranges and Dopplers of the observation "
         "files; the options of lc apply) or rtk-tc (the rtk pipeline with the IMU as the "
         "RTK solver's motion model: DD code and phase on the INS states) or rtd-tc (the same "
         "with DD code and Doppler only: code differential on the INS states) or ppp (precise "
         "point positioning, float, undifferenced and uncombined L1/L2 (Galileo E1/E5a) "
         "code and phase: needs --sp3, --clk and --antex; GPS and Galileo of --systems) or ppp-tc "
         "(the ppp pipeline with the IMU as the PPP filter's motion model: the PPP "
         "code and phase on the INS states; the options of lc apply)")
      ->check(
          CLI::IsMember({"spp", "rtd", "rtk", "lc", "spp-tc", "rtk-tc", "rtd-tc", "ppp", "ppp-tc"}))
      ->capture_default_str();
  app.add_flag("--static", args.static_rover,
               "rtk, ppp: the rover does not move (static positioning); default kinematic");
  app.add_option("--rcv-antex", args.rcv_antex,
                 "rtk: ANTEX file with the rover and base antennas (by the headers' ANT # / "
                 "TYPE); their phase-centre offsets are applied. ppp: the rover's antenna (PCO "
                 "and PCV; default: found in the --antex files)");
  app.add_option("--systems", args.systems,
                 "Systems to use, as RINEX letters: G GPS, R GLONASS, E Galileo, C BeiDou, "
                 "J QZSS, S SBAS, I NavIC")
      ->capture_default_str();
  app.add_option("--elevation-mask", args.elevation_mask_deg, "Elevation mask (deg)")
      ->check(CLI::Range(0.0, 90.0))
      ->capture_default_str();
  app.add_option("--frequencies", args.frequencies,
                 "L1: single frequency with the broadcast ionosphere; L1L2: ionosphere-free "
                 "combination of two frequencies (GPS L1/L2, Galileo E1/E5a, BeiDou B1I/B3I); "
                 "L1L2L5: rtk with a third frequency (GPS/QZSS L5, Galileo E5a, BeiDou B3I) and "
                 "the wide-lane cascade (spp as L1L2); 1, 2, 3: the same as L1, L1L2, L1L2L5")
      ->check(CLI::IsMember({"L1", "L1L2", "L1L2L5", "1", "2", "3"}))
      ->capture_default_str();
  app.add_option("--smoothing", args.smoothing_s,
                 "Carrier smoothing window of the pseudoranges in seconds (0: off)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--exclude", args.exclude, "Satellites to leave out, e.g. G01,E12");
  app.add_option("--exclude-file", args.exclude_file,
                 "File of satellites to leave out (e.g. G01 G03, separated by blanks, commas or "
                 "new lines), added to --exclude");
  app.add_option("--coordinates", args.coordinates,
                 "Output coordinates of .pos: llh (deg, m) or xyz (ECEF m)")
      ->check(CLI::IsMember({"llh", "xyz"}))
      ->capture_default_str();
  app.add_option("--time-format", args.time_format,
                 "Output time of .pos: calendar (yyyy/mm/dd hh:mm:ss.sss GPST) or week (GPS "
                 "week, TOW)")
      ->check(CLI::IsMember({"calendar", "week"}))
      ->capture_default_str();
  app.add_option("--base-position,--base-pos", args.base_position,
                 "rtd, rtk: base antenna position X,Y,Z (ECEF m); default: the base file's APPROX "
                 "POSITION XYZ");
  app.add_option("--max-base-age", args.max_base_age_s,
                 "rtd, rtk: oldest base epoch used for a rover epoch (s)")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  ProductFiles products;
  std::vector<std::string>& sp3 = products.sp3;
  std::vector<std::string>& clk = products.clk;
  std::vector<std::string>& antex = products.antex;
  app.add_option("--sp3", sp3,
                 "Precise orbit file (SP3-c/d, plain or gzip; repeat for several days): "
                 "satellite states from it instead of the broadcast ephemerides")
      ->allow_extra_args(false);
  std::vector<std::string>& ssr = products.ssr;
  app.add_option("--ssr", ssr,
                 "ppp, ppp-tc: RTCM 3 SSR file (orbit/clock corrections, e.g. from gici-ssr; "
                 "repeatable): satellite states from the broadcast ephemerides + these "
                 "corrections instead of --sp3/--clk; --antex still gives the receiver antenna "
                 "and the satellite offsets")
      ->allow_extra_args(false);
  app.add_option("--bias", products.bias,
                 "ppp, ppp-tc: Bias-SINEX file (plain or gzip; repeatable): satellite code "
                 "biases (OSB, or DSB to the clocks' reference signals, e.g. C1C-C1W) subtracted "
                 "from the pseudoranges and phase OSBs from the phases; a satellite whose signal "
                 "has none (while others do) is left out, counted. With phase OSBs --ppp-ar's "
                 "precondition holds. With --ssr the stream's own code biases are applied")
      ->allow_extra_args(false);
  app.add_option("--clk", clk,
                 "Precise clock file (RINEX clock; repeatable); without one the SP3 clocks")
      ->allow_extra_args(false);
  app.add_option("--antex", antex,
                 "ANTEX file with the satellite antenna offsets applied to the SP3 positions "
                 "(repeatable); ppp: also the satellites' PCV and, without --rcv-antex, the "
                 "receiver antenna (PCO and PCV, by the header's ANT # / TYPE)")
      ->allow_extra_args(false);
  app.add_flag("--no-solid-tide", args.no_solid_tide,
               "ppp, ppp-tc: no solid earth tide correction (for data without it: gici-sim)");
  app.add_flag("--no-windup", args.no_windup,
               "ppp, ppp-tc: no phase wind-up correction (for data without it: gici-sim)");
  app.add_flag("--ppp-ar", args.ppp_ar,
               "ppp, ppp-tc: integer ambiguity resolution (between-satellite wide lane, then L1; "
               "fixed epochs Q=1). Only for phase without satellite phase biases (e.g. gici-sim "
               "data with its own products) or with them taken off (--bias with phase OSBs); "
               "with ordinary IGS clocks and no phase biases the ambiguities are not integers "
               "and it must stay off");
  app.add_option("--missing-sat-antenna", args.missing_sat_antenna,
                 "With --sp3, a satellite without an ANTEX entry: reject (not used) or com "
                 "(used at its centre of mass)")
      ->check(CLI::IsMember({"reject", "com"}))
      ->capture_default_str();
  app.add_option("--output-format", args.output_format,
                 "Output: pos (RTKLIB .pos), nmea (GGA, RMC, GST per epoch) or tum (TUM "
                 "trajectory, ENU about the base in rtd mode, else the first solution)")
      ->check(CLI::IsMember({"pos", "nmea", "tum"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", args.quiet, "No progress bar and no summary");
  app.add_option("-o,--output", args.output, "Output file (required, here or in the YAML file)");
  std::vector<std::string> inputs;
  app.add_option("inputs", inputs,
                 "Observation and navigation files (required, here or as 'inputs' in the YAML "
                 "file; these replace the file's)");
  app.set_version_flag("--version", "gici-pos (gici-fw " GICI_VERSION ")");
  LcArgs lc;
  add_lc_options(app, lc);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  if (args.mode == "lc" || args.mode == "spp-tc" || args.mode == "rtk-tc" ||
      args.mode == "rtd-tc" || args.mode == "ppp-tc")
    return run_lc_mode(lc, args, inputs, products);

  auto options = gici::pos::to_options(args);
  if (!options.ok())
    return usage_error(options.error().message());
  if (!inputs.empty())
    options->inputs = inputs;
  apply_products(products, *options);
  if (options->output.empty())
    return usage_error("no output file: give -o FILE (or 'output' in the configuration file)");
  if (options->inputs.empty())
    return usage_error(
        "no input files (give them after the options or as 'inputs' in the "
        "configuration file)");
  options->progress = !args.quiet && isatty(STDERR_FILENO) != 0;

  auto summary = gici::pos::run(*options);
  if (!summary.ok()) {
    std::fprintf(stderr, "gici-pos: error: %.*s\n",
                 static_cast<int>(summary.error().message().size()),
                 summary.error().message().data());
    return kExitFailure;
  }
  if (!args.quiet)
    std::fputs(gici::pos::format_summary(*summary, *options).c_str(), stdout);
  return 0;
}
