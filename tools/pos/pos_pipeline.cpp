#include "pos_pipeline.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "gici/estimator/gnss/code_smoother.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/signal_bias_correction.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/bias_sinex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/rinex/text_source.hpp"
#include "gici/solution/nmea.hpp"
#include "gici/solution/tum_file.hpp"
#include "ssr_feed.hpp"

namespace gici::pos {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string systems_text(const gnss::SppConfig& cfg) {
  std::string text;
  for (GnssSystem s : kAllSystems) {
    if (cfg.systems[static_cast<std::size_t>(s)]) {
      if (!text.empty())
        text += ' ';
      text += system_name(s);
    }
  }
  return text;
}

NavSolution to_nav_solution(const gnss::SppSolution& s) {
  NavSolution n;
  n.time = s.time;
  n.quality = SolutionQuality::kSingle;
  n.position_ecef_m = s.position_ecef_m;
  n.position_cov_ecef_m2 = s.position_cov_ecef_m2;
  if (s.has_velocity)
    n.velocity_ecef_m_s = s.velocity_ecef_m_s;
  n.num_satellites = s.num_satellites;
  n.hdop = s.dops.hdop;
  n.hpl_m = s.hpl_m;
  n.vpl_m = s.vpl_m;
  return n;
}

void remove_excluded(ObsEpoch& epoch, const std::vector<SatId>& excluded) {
  if (excluded.empty())
    return;
  std::uint16_t kept = 0;
  for (std::uint16_t i = 0; i < epoch.num_sats; ++i) {
    const SatObs& s = epoch.sats[i];
    if (std::find(excluded.begin(), excluded.end(), s.sat) != excluded.end())
      continue;
    if (kept != i)
      epoch.sats[kept] = s;
    ++kept;
  }
  epoch.num_sats = kept;
}

// Where solutions go: the .pos writer, or NMEA / TUM lines into a file.
class SolutionSink {
 public:
  static Result<std::unique_ptr<SolutionSink>> open(const PosOptions& options,
                                                    const solution::PosHeader& header,
                                                    std::optional<Eigen::Vector3d> tum_origin) {
    auto sink = std::unique_ptr<SolutionSink>(new SolutionSink());
    sink->format_ = options.output_format;
    sink->path_ = options.output;
    sink->tum_origin_ = tum_origin;
    for (GnssSystem s : kAllSystems) {
      if (options.spp.systems[static_cast<std::size_t>(s)])
        sink->nmea_.systems_mask |= solution::nmea::system_bit(s);
    }
    if (sink->format_ == OutputFormat::kPos) {
      auto writer = solution::PosFileWriter::open(options.output, header, options.format);
      if (!writer.ok())
        return writer.error();
      sink->pos_ = std::move(*writer);
      return sink;
    }
    sink->file_ = std::fopen(options.output.c_str(), "wb");
    if (sink->file_ == nullptr)
      return make_error(Errc::kIo, "{}: cannot open for writing", options.output);
    return sink;
  }
  ~SolutionSink() {
    if (file_ != nullptr)
      std::fclose(file_);
  }
  SolutionSink(const SolutionSink&) = delete;
  SolutionSink& operator=(const SolutionSink&) = delete;

  Status write(const NavSolution& s, double residual_rms_m) {
    switch (format_) {
      case OutputFormat::kPos:
        return pos_->write(s);
      case OutputFormat::kNmea: {
        for (int k = 0; k < 3; ++k) {
          auto n = k == 0   ? solution::nmea::encode_gga(s, nmea_, buffer_)
                   : k == 1 ? solution::nmea::encode_rmc(s, nmea_, buffer_)
                            : solution::nmea::encode_gst(s, residual_rms_m, nmea_, buffer_);
          if (!n.ok())
            return make_error(n.error().code(), "{}: {}", path_, n.error().message());
          GICI_RETURN_IF_ERROR(put(std::string_view(buffer_.data(), *n)));
        }
        return Status::success();
      }
      case OutputFormat::kTum: {
        if (!tum_origin_)
          tum_origin_ = s.position_ecef_m;
        if (!tum_header_written_) {
          auto header = solution::format_tum_header(solution::TumFrame::kEnu, *tum_origin_);
          if (!header.ok())
            return header.error();
          GICI_RETURN_IF_ERROR(put(*header));
          tum_header_written_ = true;
        }
        auto n =
            solution::format_tum_record(s, solution::TumFrame::kEnu, *tum_origin_, tum_, buffer_);
        if (!n.ok())
          return make_error(n.error().code(), "{}: {}", path_, n.error().message());
        return put(std::string_view(buffer_.data(), *n));
      }
    }
    return Status::success();
  }

  Status close() {
    if (format_ == OutputFormat::kPos)
      return pos_->close();
    std::FILE* f = file_;
    file_ = nullptr;
    if (std::fclose(f) != 0)
      return make_error(Errc::kIo, "{}: write failed on close", path_);
    return Status::success();
  }

 private:
  SolutionSink() = default;
  Status put(std::string_view text) {
    if (std::fwrite(text.data(), 1, text.size(), file_) != text.size())
      return make_error(Errc::kIo, "{}: write failed", path_);
    return Status::success();
  }

  OutputFormat format_ = OutputFormat::kPos;
  std::string path_;
  std::optional<solution::PosFileWriter> pos_;
  std::FILE* file_ = nullptr;
  solution::nmea::EncodeOptions nmea_{0};
  solution::TumWriteOptions tum_;
  std::optional<Eigen::Vector3d> tum_origin_;
  bool tum_header_written_ = false;
  std::array<char, 512> buffer_{};
};

// "[#########-----------]  45.2 %  2880/6371 epochs  10:51:30 GPST"
void draw_progress(std::uint64_t done, std::uint64_t total, std::uint64_t solutions, GpsTime t) {
  constexpr int kWidth = 30;
  const double fraction =
      total > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : 0.0;
  char bar[kWidth + 1];
  const int filled = static_cast<int>(fraction * kWidth + 0.5);
  for (int i = 0; i < kWidth; ++i)
    bar[i] = i < filled ? '#' : '-';
  bar[kWidth] = '\0';
  const CivilTime c = t.to_civil();
  std::fprintf(stderr, "\r[%s] %5.1f %%  %llu/%llu epochs, %llu solutions  %02d:%02d:%02lld GPST ",
               bar, 100.0 * fraction, static_cast<unsigned long long>(done),
               static_cast<unsigned long long>(total), static_cast<unsigned long long>(solutions),
               c.hour, c.minute, static_cast<long long>(c.second_ns / 1'000'000'000));
  std::fflush(stderr);
}

Result<std::uint64_t> count_epochs(const std::string& path) {
  auto reader = rinex::ObsReader::open(path);
  if (!reader.ok())
    return reader.error();
  auto epoch = std::make_unique<ObsEpoch>();
  std::uint64_t n = 0;
  for (;;) {
    auto more = (*reader)->read_epoch(*epoch);
    if (!more.ok())
      return more.error();
    if (!*more)
      return n;
    ++n;
  }
}

}  // namespace

Result<InputKind> detect_input(const std::string& path) {
  auto source = rinex::TextSource::open(path);
  if (!source.ok())
    return source.error();
  std::string_view line;
  auto got = (*source)->next_line(line);
  if (!got.ok())
    return got.error();
  if (!*got)
    return make_error(Errc::kParse, "{}: empty file", path);
  const std::string_view label = line.size() > 60 ? line.substr(60) : std::string_view{};
  const std::string_view type = line.size() > 20 ? line.substr(20, 20) : std::string_view{};
  if (line.find("COMPACT RINEX") != std::string_view::npos || label.starts_with("CRINEX VERS"))
    return InputKind::kObservation;
  if (label.starts_with("RINEX VERSION / TYPE")) {
    if (type.starts_with("O"))
      return InputKind::kObservation;
    if (type.starts_with("N") || type.starts_with("G") || type.starts_with("H"))
      return InputKind::kNavigation;
  }
  return make_error(Errc::kUnsupported,
                    "{}: not a RINEX observation or navigation file (first line '{}')", path,
                    line.substr(0, std::min<std::size_t>(line.size(), 80)));
}

Result<RunSummary> run(const PosOptions& options) {
  const auto start = Clock::now();
  RunSummary summary;
  for (const std::string& path : options.inputs) {
    auto kind = detect_input(path);
    if (!kind.ok())
      return kind.error();
    if (*kind == InputKind::kObservation) {
      if (summary.rover.empty()) {
        summary.rover = path;
      } else if ((options.mode == Mode::kRtd || options.mode == Mode::kRtk) &&
                 summary.base.empty()) {
        summary.base = path;
      } else {
        return make_error(Errc::kUnsupported, "{}: one observation file too many for --mode {}",
                          path,
                          options.mode == Mode::kRtd   ? "rtd (rover, base)"
                          : options.mode == Mode::kRtk ? "rtk (rover, base)"
                          : options.mode == Mode::kPpp ? "ppp"
                                                       : "spp");
      }
    } else {
      summary.navigation.push_back(path);
    }
  }
  if (summary.rover.empty())
    return make_error(Errc::kInvalidArgument, "no observation file among the inputs");
  if (summary.navigation.empty())
    return make_error(Errc::kInvalidArgument, "no navigation file among the inputs");
  if ((options.mode == Mode::kRtd || options.mode == Mode::kRtk) && summary.base.empty()) {
    return make_error(Errc::kInvalidArgument,
                      "--mode {} needs a second observation file, the base (rover first)",
                      options.mode == Mode::kRtd ? "rtd" : "rtk");
  }

  // Ephemerides enter the store in time order as the epochs advance, each
  // once the epoch is within its validity window (as a receiver would have
  // received them, plus the look-ahead a file allows). 128 per satellite
  // covers the densest case: Galileo I/NAV and F/NAV every 10 min over +-4 h.
  auto store = std::make_unique<gnss::EphemerisStore>(128);
  NavData all;
  IonoUtcParams iono;
  for (const std::string& path : summary.navigation) {
    auto nav = rinex::read_nav_file(path);
    if (!nav.ok())
      return nav.error();
    all.kepler.insert(all.kepler.end(), nav->data.kepler.begin(), nav->data.kepler.end());
    all.glonass.insert(all.glonass.end(), nav->data.glonass.begin(), nav->data.glonass.end());
    all.sbas.insert(all.sbas.end(), nav->data.sbas.begin(), nav->data.sbas.end());
    const IonoUtcParams& p = nav->data.iono_utc;
    if (p.gps_klobuchar)
      iono.gps_klobuchar = p.gps_klobuchar;
    if (p.beidou_klobuchar)
      iono.beidou_klobuchar = p.beidou_klobuchar;
    if (p.qzss_klobuchar)
      iono.qzss_klobuchar = p.qzss_klobuchar;
    if (p.galileo_nequick)
      iono.galileo_nequick = p.galileo_nequick;
  }
  summary.ephemerides = all.kepler.size() + all.glonass.size() + all.sbas.size();
  const auto by_toe = [](const auto& a, const auto& b) { return a.toe < b.toe; };
  std::sort(all.kepler.begin(), all.kepler.end(), by_toe);
  std::sort(all.glonass.begin(), all.glonass.end(), by_toe);
  std::sort(all.sbas.begin(), all.sbas.end(),
            [](const SbasEphemeris& a, const SbasEphemeris& b) { return a.t0 < b.t0; });
  std::size_t next_kepler = 0;
  std::size_t next_glonass = 0;
  std::size_t next_sbas = 0;
  const auto feed = [&](GpsTime t) {
    for (; next_kepler < all.kepler.size(); ++next_kepler) {
      const KeplerEphemeris& e = all.kepler[next_kepler];
      if (e.toe > t + Duration::from_seconds(gnss::ephemeris_validity_s(e.sat.system)))
        break;
      (void)store->add(e);
    }
    for (; next_glonass < all.glonass.size(); ++next_glonass) {
      const GlonassEphemeris& e = all.glonass[next_glonass];
      if (e.toe > t + Duration::from_seconds(gnss::ephemeris_validity_s(GnssSystem::kGlonass)))
        break;
      (void)store->add(e);
    }
    for (; next_sbas < all.sbas.size(); ++next_sbas) {
      const SbasEphemeris& e = all.sbas[next_sbas];
      if (e.t0 > t + Duration::from_seconds(gnss::ephemeris_validity_s(GnssSystem::kSbas)))
        break;
      (void)store->add(e);
    }
  };

  // Precise products, when given.
  auto orbit = std::make_unique<PreciseOrbit>();
  auto clocks = std::make_unique<PreciseClock>();
  AntennaSet antennas;
  for (const std::string& path : options.sp3) {
    auto sp3 = products::read_sp3_file(path, *orbit);
    if (!sp3.ok())
      return sp3.error();
  }
  orbit->finalize();
  for (const std::string& path : options.clock) {
    auto clk = products::read_clock_file(path, *clocks);
    if (!clk.ok())
      return clk.error();
  }
  clocks->finalize();
  for (const std::string& path : options.antex) {
    auto atx = products::read_antex_file(path);
    if (!atx.ok())
      return atx.error();
    for (const Antenna& a : atx->antennas.antennas()) {
      if (a.is_satellite())
        ++summary.precise_antennas;
      antennas.add(a);
    }
  }
  summary.precise_satellites = options.sp3.empty() ? 0 : orbit->satellites().size();
  if (!options.sp3.empty() && summary.precise_satellites == 0)
    return make_error(Errc::kInvalidArgument, "{}: no satellite positions in the SP3 files",
                      options.sp3.front());
  if (!options.sp3.empty() && options.antex.empty() &&
      options.missing_antenna == gnss::MissingAntenna::kReject) {
    return make_error(Errc::kInvalidArgument,
                      "SP3 orbits are centres of mass: give the satellite antenna offsets "
                      "(--antex FILE) or use them as they are (--missing-sat-antenna com)");
  }
  const bool use_ssr = !options.ssr.empty();
  if (use_ssr && (options.mode != Mode::kPpp || !options.sp3.empty() || !options.clock.empty()))
    return make_error(Errc::kInvalidArgument,
                      "--ssr is for --mode ppp and ppp-tc, in place of --sp3 and --clk");
  if (use_ssr && options.antex.empty() && options.missing_antenna == gnss::MissingAntenna::kReject)
    return make_error(Errc::kInvalidArgument,
                      "--ssr: the corrections give the antenna phase centre, PPP the centre of "
                      "mass: give the satellite antenna offsets (--antex FILE) or use them as "
                      "they are (--missing-sat-antenna com)");
  if (options.mode == Mode::kPpp && !use_ssr && (options.sp3.empty() || options.clock.empty()))
    return make_error(Errc::kInvalidArgument,
                      "--mode ppp needs precise orbits and clocks (--sp3 FILE --clk FILE) or SSR "
                      "corrections (--ssr FILE)");
  if (options.sp3.empty() && !use_ssr && (!options.clock.empty() || !options.antex.empty()))
    return make_error(Errc::kInvalidArgument,
                      "clock or ANTEX files given without SP3 orbits (--sp3)");
  if (!options.bias.empty() && options.mode != Mode::kPpp)
    return make_error(Errc::kInvalidArgument, "--bias is for --mode ppp and ppp-tc");
  if (!options.bias.empty() && use_ssr)
    return make_error(Errc::kInvalidArgument,
                      "--bias with --ssr: the stream's own code biases are the ones that match "
                      "its clocks (they are applied); the Bias-SINEX files are for --sp3/--clk");
  SignalBiasSet bias_set;
  int bias_records = 0, bias_skipped = 0;
  for (const std::string& path : options.bias) {
    auto bsx = products::read_bias_sinex_file(path);
    if (!bsx.ok())
      return bsx.error();
    for (const SignalBias& b : bsx->biases.entries())
      bias_set.add(b);
    bias_records += bsx->dsb + bsx->isb + bsx->osb;
    bias_skipped += bsx->unsupported_records;
  }
  bias_set.finalize();
  if (!options.bias.empty())
    summary.bias_line = fmt::format(
        "  biases: {} Bias-SINEX files, {} records ({} skipped: satellite or signal unknown)\n",
        options.bias.size(), bias_records, bias_skipped);
  gnss::PreciseStatesOptions precise_options;
  precise_options.missing_antenna = options.missing_antenna;
  const gnss::PreciseStates precise(*orbit, options.clock.empty() ? nullptr : clocks.get(),
                                    &antennas, store.get(), precise_options);
  gnss::SsrStatesOptions ssr_options;
  ssr_options.missing_antenna = options.missing_antenna;
  gnss::SsrStates ssr(*store, &antennas, ssr_options);
  std::unique_ptr<SsrFeed> ssr_feed;
  if (use_ssr) {
    auto opened = SsrFeed::open(options.ssr);
    if (!opened.ok())
      return opened.error();
    ssr_feed = std::move(*opened);
  }
  const gnss::BroadcastStates broadcast(*store);
  const gnss::SatelliteStateSource& states =
      options.sp3.empty() ? static_cast<const gnss::SatelliteStateSource&>(broadcast) : precise;

  auto reader = rinex::ObsReader::open(summary.rover);
  if (!reader.ok())
    return reader.error();
  std::unique_ptr<rinex::ObsReader> base_reader;
  const bool differential = options.mode == Mode::kRtd || options.mode == Mode::kRtk;
  if (differential) {
    auto opened = rinex::ObsReader::open(summary.base);
    if (!opened.ok())
      return opened.error();
    base_reader = std::move(*opened);
    if (options.base_position) {
      summary.base_position = *options.base_position;
    } else if (base_reader->header().station.approx_position_ecef_m) {
      const auto& p = *base_reader->header().station.approx_position_ecef_m;
      summary.base_position = Eigen::Vector3d(p[0], p[1], p[2]);
      summary.base_position_from_header = true;
    } else {
      return make_error(Errc::kInvalidArgument,
                        "{}: no APPROX POSITION XYZ in the header; give --base-position X,Y,Z",
                        summary.base);
    }
    if (summary.base_position.norm() < 6.0e6) {
      return make_error(Errc::kInvalidArgument,
                        "base position {:.3f} {:.3f} {:.3f} is not on the Earth's surface",
                        summary.base_position.x(), summary.base_position.y(),
                        summary.base_position.z());
    }
  }

  solution::PosHeader header;
  header.program = "gici-pos (gici-fw " GICI_VERSION ")";
  header.input_files = options.inputs;
  header.pos_mode = options.mode == Mode::kRtd                             ? "DGPS"
                    : options.mode == Mode::kRtk && !options.rtk.use_phase ? "DGPS"
                    : options.mode == Mode::kRtk ? (options.rtk.kinematic ? "Kinematic" : "Static")
                    : options.mode == Mode::kPpp
                        ? (options.ppp.kinematic ? "PPP Kinematic" : "PPP Static")
                        : "Single";
  if (differential)
    header.reference_position_ecef_m = summary.base_position;
  header.elevation_mask_deg = options.spp.elevation_mask_rad * 180.0 / 3.14159265358979323846;
  header.navigation_systems = systems_text(options.spp);
  if (options.mode == Mode::kRtk) {
    header.other.emplace_back("freqs", options.rtk.frequencies == 1   ? "L1/E1/B1I"
                                       : options.rtk.frequencies == 2 ? "L1+L2/E5b/B2I"
                                                                      : "L1+L2+L5/E5b+E5a/B2I+B3I");
    header.other.emplace_back("amb res", options.rtk.ambiguity_resolution && options.rtk.use_phase
                                             ? "continuous, MLAMBDA, partial"
                                             : std::string("off"));
  } else if (options.mode == Mode::kPpp) {
    header.other.emplace_back("freqs", "L1+L2 / E1+E5a, uncombined, ionosphere estimated");
  } else {
    header.other.emplace_back("freqs", options.spp.frequencies == gnss::SppFrequencies::kSingle
                                           ? "L1"
                                           : "L1+L2 (ionosphere-free)");
  }
  const bool smoothing_on =
      options.smoothing_s > 0.0 && options.mode != Mode::kRtk && options.mode != Mode::kPpp;
  header.other.emplace_back("smoothing", smoothing_on
                                             ? fmt::format("carrier, {:g} s", options.smoothing_s)
                                             : std::string("off"));
  header.other.emplace_back("orbits", !options.ssr.empty()  ? std::string("broadcast + SSR")
                                      : options.sp3.empty() ? std::string("broadcast")
                                                            : std::string("precise (SP3)"));
  auto writer = SolutionSink::open(
      options, header,
      differential ? std::optional<Eigen::Vector3d>(summary.base_position) : std::nullopt);
  if (!writer.ok())
    return writer.error();
  std::uint64_t total_epochs = 0;
  if (options.progress) {
    auto counted = count_epochs(summary.rover);
    if (!counted.ok())
      return counted.error();
    total_epochs = *counted;
  }

  gnss::SppSolver solver(options.spp);
  std::unique_ptr<gnss::RtkSolver> rtk;
  std::vector<double> epoch_times;
  if (options.mode == Mode::kRtk) {
    gnss::RtkConfig rtk_config = options.rtk;
    if (!options.receiver_antex.empty()) {
      auto atx = products::read_antex_file(options.receiver_antex);
      if (!atx.ok())
        return atx.error();
      // Offsets per system and slot; a system the file lacks takes GPS's
      // value of the same slot (L1, L2).
      const auto fill = [&](const std::string& who, const std::string& name,
                            gnss::RtkConfig::PcoTable& table) -> Status {
        const Antenna* antenna = atx->antennas.receiver_by_name(name, true);
        if (antenna == nullptr)
          return make_error(Errc::kNotFound, "{}: no antenna '{}' (the {}'s ANT # / TYPE)",
                            options.receiver_antex, name, who);
        for (GnssSystem s : kAllSystems) {
          for (int slot = 0; slot < gnss::kRtkMaxFrequencies; ++slot) {
            const int band = gnss::rtk_band(s, slot);
            if (band == 0)
              continue;
            auto pco = antenna->pco_m(AntennaFrequency{s, static_cast<std::uint8_t>(band)});
            if (!pco.ok())
              pco = antenna->pco_m(AntennaFrequency{
                  GnssSystem::kGps,
                  static_cast<std::uint8_t>(gnss::rtk_band(GnssSystem::kGps, slot))});
            if (!pco.ok() && slot == 2)  // no L5 entry: L2's, the nearest carrier
              pco = antenna->pco_m(AntennaFrequency{GnssSystem::kGps, 2});
            if (!pco.ok())
              return make_error(Errc::kNotFound, "{}: antenna '{}' has no offset for {} band {}",
                                options.receiver_antex, name, system_name(s), band);
            // ANTEX receivers: north, east, up.
            table[static_cast<std::size_t>(s)][static_cast<std::size_t>(slot)] = {
                pco->y(), pco->x(), pco->z()};
          }
        }
        return Status::success();
      };
      GICI_RETURN_IF_ERROR(
          fill("rover", (*reader)->header().station.antenna_type, rtk_config.rover_pco_enu_m));
      GICI_RETURN_IF_ERROR(
          fill("base", base_reader->header().station.antenna_type, rtk_config.base_pco_enu_m));
    }
    auto created = gnss::RtkSolver::create(rtk_config, states, options.rtk_motion);
    if (!created.ok())
      return created.error();
    rtk = std::move(*created);
  }
  std::unique_ptr<gnss::PppSolver> ppp;
  AntennaSet receiver_antennas;
  const gnss::SignalBiasCorrection bsx_biases(bias_set);
  const gnss::SignalBiasCorrection ssr_biases(ssr);
  if (options.mode == Mode::kPpp) {
    gnss::PppConfig ppp_config = options.ppp;
    const rinex::ObsHeader& h = (*reader)->header();
    // ANTENNA: DELTA H/E/N -> east, north, up.
    ppp_config.arp_enu_m =
        Eigen::Vector3d(h.station.antenna_delta_hen_m[1], h.station.antenna_delta_hen_m[2],
                        h.station.antenna_delta_hen_m[0]);
    if (!options.receiver_antex.empty()) {
      auto atx = products::read_antex_file(options.receiver_antex);
      if (!atx.ok())
        return atx.error();
      receiver_antennas = std::move(atx->antennas);
    }
    const Antenna* rcv = receiver_antennas.receiver_by_name(h.station.antenna_type, true);
    if (rcv == nullptr)
      rcv = antennas.receiver_by_name(h.station.antenna_type, true);
    if (rcv == nullptr && (!options.receiver_antex.empty() || !options.antex.empty()))
      return make_error(Errc::kNotFound,
                        "{}: antenna '{}' (ANT # / TYPE) is in none of the ANTEX files",
                        summary.rover, h.station.antenna_type);
    ppp_config.receiver_antenna = rcv;
    summary.receiver_antenna = rcv != nullptr ? rcv->type : std::string();
    ppp_config.satellite_antennas = &antennas;
    ppp_config.signal_biases =
        use_ssr ? &ssr_biases : (options.bias.empty() ? nullptr : &bsx_biases);
    auto created = use_ssr ? gnss::PppSolver::create(ppp_config, ssr)
                           : gnss::PppSolver::create(ppp_config, precise);
    if (!created.ok())
      return created.error();
    ppp = std::move(*created);
    ppp->set_motion(options.ppp_motion);
  }
  gnss::CodeSmootherConfig smoothing;
  smoothing.window_s = std::max(options.smoothing_s, 1.0);
  gnss::CodeSmoother smoother(smoothing);
  auto epoch = std::make_unique<ObsEpoch>();
  auto base_epoch = std::make_unique<ObsEpoch>();
  auto base_next = std::make_unique<ObsEpoch>();
  bool base_have = false;
  bool base_next_valid = false;
  bool base_done = false;
  // The newest base epoch not later than t (the base file is read ahead by one).
  const auto advance_base = [&](GpsTime t) -> Status {
    for (;;) {
      if (!base_next_valid && !base_done) {
        auto more = base_reader->read_epoch(*base_next);
        if (!more.ok())
          return more.error();
        base_next_valid = *more;
        base_done = !*more;
      }
      if (!base_next_valid || base_next->time > t)
        return Status::success();
      std::swap(base_epoch, base_next);
      base_have = true;
      base_next_valid = false;
    }
  };
  auto last_progress = Clock::now();
  for (;;) {
    const auto t_read = Clock::now();
    auto more = (*reader)->read_epoch(*epoch);
    summary.read_s += seconds_since(t_read);
    if (!more.ok())
      return more.error();
    if (!*more)
      break;
    ++summary.epochs;
    const auto t_solve = Clock::now();
    feed(epoch->time);
    if (ssr_feed)
      ssr_feed->advance(epoch->time, ssr);
    remove_excluded(*epoch, options.excluded);
    if (smoothing_on)
      smoother.apply(*epoch);  // not in rtk mode: code and phase stay raw
    gnss::SppSolution sol;
    if (differential) {
      GICI_RETURN_IF_ERROR(advance_base(epoch->time));
      if (!base_have || (epoch->time - base_epoch->time).to_seconds() > options.max_base_age_s) {
        ++summary.no_base_epoch;
        if (summary.first_unsolved.size() < RunSummary::kMaxListedUnsolved) {
          summary.first_unsolved.push_back(
              {epoch->time,
               base_have ? fmt::format("base epoch older than {:g} s", options.max_base_age_s)
                         : std::string("no base epoch yet")});
        }
        summary.solve_s += seconds_since(t_solve);
        continue;
      }
      if (options.mode == Mode::kRtk) {
        // The SPP solution seeds the first epoch and guards the prediction.
        sol = solver.solve(*epoch, states, iono);
        if (!summary.first_epoch)
          summary.first_epoch = epoch->time;
        const Eigen::Vector3d approx =
            sol.ok() ? sol.position_ecef_m : Eigen::Vector3d(summary.base_position);
        if (options.before_rtk_epoch)
          GICI_RETURN_IF_ERROR(options.before_rtk_epoch(epoch->time));
        auto r = rtk->update(*epoch, *base_epoch, summary.base_position, approx);
        if (!r.ok())
          return make_error(r.error().code(), "{}: epoch {:.1f}: {}", summary.rover,
                            static_cast<double>(epoch->time.ns()) * 1e-9, r.error().message());
        if (options.after_rtk_epoch)
          options.after_rtk_epoch(*r);
        const double epoch_s = seconds_since(t_solve);
        summary.solve_s += epoch_s;
        epoch_times.push_back(epoch_s);
        if (!r->ok()) {
          ++summary.by_status[static_cast<std::size_t>(gnss::SppStatus::kTooFewSatellites)];
          if (summary.first_unsolved.size() < RunSummary::kMaxListedUnsolved)
            summary.first_unsolved.push_back({epoch->time, "rtk: too few double differences"});
          continue;
        }
        NavSolution out;
        out.time = r->time;
        out.quality = r->status == gnss::RtkStatus::kFixed ? SolutionQuality::kFix
                      : options.rtk.use_phase              ? SolutionQuality::kFloat
                                                           : SolutionQuality::kDgps;
        out.position_ecef_m = r->position_ecef_m;
        out.position_cov_ecef_m2 = r->position_cov_ecef_m2;
        out.velocity_ecef_m_s = r->velocity_ecef_m_s;
        out.num_satellites = r->num_satellites;
        out.age_s = r->age_s;
        out.ratio = r->ratio;
        if (r->status == gnss::RtkStatus::kFixed) {
          ++summary.fixed;
          if (!summary.first_fix)
            summary.first_fix = epoch->time;
        } else {
          ++summary.floated;
        }
        GICI_RETURN_IF_ERROR((*writer)->write(out, 0.0));
        ++summary.solutions;
        if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(100)) {
          last_progress = Clock::now();
          draw_progress(summary.epochs, total_epochs, summary.solutions, epoch->time);
        }
        continue;
      }
      sol = solver.solve_differential(*epoch, *base_epoch, summary.base_position, states, iono);
    } else if (options.mode == Mode::kPpp) {
      // The SPP solution (ionosphere-free code) seeds the first epoch.
      sol = solver.solve(*epoch, states, iono);
      if (!summary.first_epoch)
        summary.first_epoch = epoch->time;
      if (options.before_ppp_epoch)
        GICI_RETURN_IF_ERROR(options.before_ppp_epoch(epoch->time, sol));
      auto r = ppp->update(*epoch, sol.ok() ? sol.position_ecef_m : Eigen::Vector3d::Zero());
      if (!r.ok())
        return make_error(r.error().code(), "{}: epoch {:.1f}: {}", summary.rover,
                          static_cast<double>(epoch->time.ns()) * 1e-9, r.error().message());
      if (options.after_ppp_epoch)
        options.after_ppp_epoch(*r);
      const double epoch_s = seconds_since(t_solve);
      summary.solve_s += epoch_s;
      epoch_times.push_back(r->epoch_time_s);
      if (!r->ok()) {
        ++summary.by_status[static_cast<std::size_t>(gnss::SppStatus::kTooFewSatellites)];
        if (summary.first_unsolved.size() < RunSummary::kMaxListedUnsolved)
          summary.first_unsolved.push_back({epoch->time, "ppp: too few satellites"});
        continue;
      }
      NavSolution out;
      out.time = r->time;
      out.quality =
          r->status == gnss::PppStatus::kFixed ? SolutionQuality::kFix : SolutionQuality::kPpp;
      out.position_ecef_m = r->position_ecef_m;
      out.position_cov_ecef_m2 = r->position_cov_ecef_m2;
      out.num_satellites = r->num_satellites;
      if (r->status == gnss::PppStatus::kFixed)
        ++summary.fixed;
      else
        ++summary.floated;
      GICI_RETURN_IF_ERROR((*writer)->write(out, 0.0));
      ++summary.solutions;
      if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(100)) {
        last_progress = Clock::now();
        draw_progress(summary.epochs, total_epochs, summary.solutions, epoch->time);
      }
      continue;
    } else {
      sol = solver.solve(*epoch, states, iono);
      if (options.on_spp_epoch)
        options.on_spp_epoch(*epoch, sol, solver, states, iono);
    }
    summary.solve_s += seconds_since(t_solve);
    ++summary.by_status[static_cast<std::size_t>(sol.status)];
    for (std::size_t i = 0; i < gnss::kNumSppRejects; ++i) {
      summary.rejects[i] += sol.rejects[i];
      summary.epochs_with_reject[i] += sol.rejects[i] > 0 ? 1 : 0;
    }
    if (!sol.ok() && summary.first_unsolved.size() < RunSummary::kMaxListedUnsolved)
      summary.first_unsolved.push_back({epoch->time, std::string(gnss::to_string(sol.status))});
    summary.excluded_by_fde += static_cast<std::uint64_t>(sol.num_excluded);
    if (sol.ok()) {
      NavSolution out = to_nav_solution(sol);
      if (options.mode == Mode::kRtd) {
        out.quality = SolutionQuality::kDgps;
        out.age_s = (epoch->time - base_epoch->time).to_seconds();
      }
      GICI_RETURN_IF_ERROR((*writer)->write(out, sol.residual_rms_m));
      ++summary.solutions;
    }
    if (options.progress && Clock::now() - last_progress > std::chrono::milliseconds(100)) {
      last_progress = Clock::now();
      draw_progress(summary.epochs, total_epochs, summary.solutions, epoch->time);
    }
  }
  if (options.progress) {
    draw_progress(summary.epochs, total_epochs, summary.solutions, epoch->time);
    std::fputc('\n', stderr);
  }
  GICI_RETURN_IF_ERROR((*writer)->close());
  if (ppp)
    summary.ppp = ppp->counters();
  if (rtk) {
    summary.rtk = rtk->counters();
    summary.rtk_graph = rtk->graph().counters();
    summary.rtk_solve_times = rtk->graph().solve_time_stats();
  }
  if (rtk || ppp) {
    if (!epoch_times.empty()) {
      std::sort(epoch_times.begin(), epoch_times.end());
      const auto rank = [&](double q) {
        const auto n = epoch_times.size();
        auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(n)));
        return epoch_times[std::min(n - 1, k > 0 ? k - 1 : 0)];
      };
      summary.epoch_median_s = rank(0.5);
      summary.epoch_p99_s = rank(0.99);
      summary.epoch_max_s = epoch_times.back();
    }
  }
  summary.total_s = seconds_since(start);
  if (ssr_feed) {
    const SsrFeedCounts c = ssr_feed->counts();
    const gnss::SsrCounts& k = ssr.counts();
    summary.ssr_line = fmt::format(
        "  ssr: {} files, {} messages ({} decode errors{}{}, {} bytes outside frames); lookups "
        "refused: {} no orbit, {} no clock, {} stale orbit, {} stale clock, {} IOD SSR, {} no "
        "ephemeris of the IOD, {} no antenna\n",
        options.ssr.size(), c.messages, c.decode_errors, c.first_error.empty() ? "" : ": ",
        c.first_error, c.dropped_bytes, k.no_orbit, k.no_clock, k.stale_orbit, k.stale_clock,
        k.iod_ssr_mismatch, k.no_iod_match, k.no_antenna);
  }
  return summary;
}

std::string format_summary(const RunSummary& s, const PosOptions& options) {
  std::string out;
  out += fmt::format("gici-pos: {} -> {}\n", s.rover, options.output);
  out +=
      fmt::format("  navigation: {} files, {} ephemerides\n", s.navigation.size(), s.ephemerides);
  if (s.precise_satellites > 0) {
    out += fmt::format(
        "  precise products: {} SP3, {} clock, {} ANTEX files; {} satellites, {} satellite "
        "antennas\n",
        options.sp3.size(), options.clock.size(), options.antex.size(), s.precise_satellites,
        s.precise_antennas);
  }
  out += s.ssr_line;
  out += s.bias_line;
  out += fmt::format("  epochs: {}, solutions: {} ({:.1f} %)\n", s.epochs, s.solutions,
                     s.epochs > 0 ? 100.0 * static_cast<double>(s.solutions) / s.epochs : 0.0);
  for (std::size_t i = 1; i < s.by_status.size(); ++i) {
    if (s.by_status[i] > 0) {
      out += fmt::format("  epochs not solved, {}: {}\n",
                         gnss::to_string(static_cast<gnss::SppStatus>(i)), s.by_status[i]);
    }
  }
  for (std::size_t i = 0; i < s.rejects.size(); ++i) {
    if (s.rejects[i] > 0) {
      out += fmt::format("  satellite-epochs not used, {}: {} (in {} epochs)\n",
                         gnss::to_string(static_cast<gnss::SppReject>(i)), s.rejects[i],
                         s.epochs_with_reject[i]);
    }
  }
  if (s.no_base_epoch > 0)
    out += fmt::format("  epochs not solved, no base epoch within the age limit: {}\n",
                       s.no_base_epoch);
  for (const RunSummary::Unsolved& u : s.first_unsolved) {
    const CivilTime c = u.time.to_civil();
    out += fmt::format("  unsolved epoch {:04d}/{:02d}/{:02d} {:02d}:{:02d}:{:06.3f} GPST: {}\n",
                       c.year, c.month, c.day, c.hour, c.minute,
                       static_cast<double>(c.second_ns) * 1e-9, u.reason);
  }
  const std::uint64_t unsolved = s.epochs - s.solutions;
  if (unsolved > s.first_unsolved.size())
    out += fmt::format("  ... {} unsolved epochs in all\n", unsolved);
  if (options.mode == Mode::kRtk) {
    const gnss::RtkCounters& c = s.rtk;
    out += fmt::format("  rtk: fixed {} ({:.1f} % of the epochs), float {}\n", s.fixed,
                       s.epochs > 0 ? 100.0 * static_cast<double>(s.fixed) / s.epochs : 0.0,
                       s.floated);
    if (s.first_fix && s.first_epoch)
      out += fmt::format("  rtk: first fix {:.1f} s after the first epoch\n",
                         (*s.first_fix - *s.first_epoch).to_seconds());
    out += fmt::format(
        "  rtk: outliers code {} phase {}; ambiguity resets LLI {} gap {} slip detector {}; "
        "ambiguities added {}\n",
        c.code_outliers, c.phase_outliers, c.resets_lli, c.resets_gap, c.resets_slip_detector,
        c.ambiguities_added);
    out += fmt::format(
        "  rtk: AR attempts {}, not validated {}, rejected by the fixed-residual check {}, "
        "covariance failures {}\n",
        c.ar_attempts, c.ar_failed, c.fix_check_rejected, c.covariance_failed);
    out += fmt::format("  rtk: time per epoch median {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms\n",
                       1e3 * s.epoch_median_s, 1e3 * s.epoch_p99_s, 1e3 * s.epoch_max_s);
  }
  if (options.mode == Mode::kPpp) {
    const gnss::PppCounters& c = s.ppp;
    out += fmt::format(
        "  ppp: {} ({}), receiver antenna {}\n", options.ppp.kinematic ? "kinematic" : "static",
        options.ppp.use_galileo ? (options.ppp.use_gps ? "GPS+Galileo" : "Galileo") : "GPS",
        s.receiver_antenna.empty() ? std::string("none (no PCO/PCV)") : s.receiver_antenna);
    out += fmt::format(
        "  ppp: satellite-epochs left out: no orbit/clock {}, no satellite antenna {}, eclipse "
        "{}, below mask {}, missing signals {}\n",
        c.no_state, c.no_antenna, c.eclipse, c.below_mask, c.missing_signals);
    out += fmt::format(
        "  ppp: outliers code {} phase {}; slip resets {}, gap resets {}, ambiguities added {}\n",
        c.code_outliers, c.phase_outliers, c.slip_resets, c.gap_resets, c.ambiguities_added);
    if (!options.bias.empty() || !options.ssr.empty()) {
      const gnss::SignalBiasCounts& b = c.biases;
      using B = gnss::BiasApplied;
      const auto n = [](const auto& a, B k) { return a[static_cast<std::size_t>(k)]; };
      out += fmt::format(
          "  ppp: signal biases (signal-epochs): code OSB {}, DSB {}, clock reference {}, SSR "
          "{}, none {}, missing {}; phase OSB {}, SSR {}, none {}, missing {}; satellite-epochs "
          "left out (a missing bias) {}\n",
          n(b.code, B::kOsb), n(b.code, B::kDsb), n(b.code, B::kReference), n(b.code, B::kSsr),
          n(b.code, B::kNone), n(b.code, B::kMissing), n(b.phase, B::kOsb), n(b.phase, B::kSsr),
          n(b.phase, B::kNone), n(b.phase, B::kMissing), b.satellites_left_out);
    }
    if (options.ppp.ambiguity_resolution)
      out += fmt::format(
          "  ppp-ar: fixed {} of {} solved epochs; attempts {}, wide lane not validated {}, L1 "
          "not validated {}, refused by the position guard {}, too few SDs {}; SD pairs held {}\n",
          c.ar_fixed, c.solved, c.ar_attempts, c.ar_wide_refused, c.ar_ratio_refused,
          c.ar_guard_refused, c.ar_too_few, c.ar_holds);
    out +=
        fmt::format("  ppp: filter time per epoch median {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms\n",
                    1e3 * s.epoch_median_s, 1e3 * s.epoch_p99_s, 1e3 * s.epoch_max_s);
  }
  const double per_epoch_us = s.epochs > 0 ? 1e6 * s.total_s / static_cast<double>(s.epochs) : 0.0;
  const double solve_us = s.epochs > 0 ? 1e6 * s.solve_s / static_cast<double>(s.epochs) : 0.0;
  const double read_us = s.epochs > 0 ? 1e6 * s.read_s / static_cast<double>(s.epochs) : 0.0;
  out += fmt::format(
      "  time: {:.2f} s in all, {:.1f} us per epoch ({:.1f} us reading, {:.1f} us solving)\n",
      s.total_s, per_epoch_us, read_us, solve_us);
  return out;
}

}  // namespace gici::pos
