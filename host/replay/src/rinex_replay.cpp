#include "gici/replay/rinex_replay.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <random>
#include <span>
#include <utility>

#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/drivers/tersus/oem4_bytes.hpp"
#include "gici/drivers/tersus/oem4_encode.hpp"
#include "gici/drivers/tersus/oem4_header.hpp"
#include "gici/drivers/tersus/oem4_logs.hpp"
#include "gici/drivers/tersus/oem4_message_ids.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"

namespace gici::replay {
namespace {

namespace tersus = drivers::tersus;

// Largest ephemeris frame the encoders write (GPSEPHEM 28 + 224 + 4 bytes).
constexpr std::size_t kEphemerisFrameBytes = 512;

std::int64_t gps_ms(GpsTime t) {
  return t.ns() / 1'000'000;
}

Result<std::size_t> encode_ephemeris(const KeplerEphemeris& eph, GpsTime time,
                                     const tersus::Oem4FrameOptions& options,
                                     std::span<std::uint8_t> out, bool& encodable) {
  encodable = true;
  switch (eph.sat.system) {
    case GnssSystem::kGps:
      return tersus::encode_gpsephem(eph, time, options, out);
    case GnssSystem::kGalileo:
      return tersus::encode_galephemeris(eph, time, options, out);
    case GnssSystem::kBeidou:
      return tersus::encode_bdsephemeris(eph, time, options, out);
    default:
      encodable = false;
      return std::size_t{0};
  }
}

// Late epochs: the bursts in the order they are sent, their bytes moved to
// match so that the plan's offsets increase with time again (the stream
// faults, insert_garbage and drop_bytes, rely on that).
void put_in_time_order(ReplayPlan& plan) {
  std::stable_sort(plan.bursts.begin(), plan.bursts.end(),
                   [](const ReplayBurst& a, const ReplayBurst& b) { return a.t_ns < b.t_ns; });
  std::vector<std::uint8_t> bytes;
  bytes.reserve(plan.bytes.size());
  for (ReplayBurst& b : plan.bursts) {
    const std::uint64_t offset = bytes.size();
    bytes.insert(bytes.end(), plan.bytes.begin() + static_cast<std::ptrdiff_t>(b.offset),
                 plan.bytes.begin() + static_cast<std::ptrdiff_t>(b.offset + b.size));
    b.offset = offset;
  }
  plan.bytes = std::move(bytes);
}

// The antenna displaced by d_ecef_m from r_ecef_m (ReplayAntennaJump).
void displace_antenna(ObsEpoch& epoch, const Eigen::Vector3d& r_ecef_m,
                      const Eigen::Vector3d& d_ecef_m,
                      const SatellitePositionFn& satellite_position, RinexReplayStats& st) {
  for (SatObs& sat : epoch.view()) {
    double travel_s = 0.075;  // about a GNSS signal's; the code's when there is one
    for (const SignalObs& s : sat.view()) {
      if (s.has(SignalObs::kHasCode) && s.pseudorange_m > 0.0) {
        travel_s = s.pseudorange_m / kSpeedOfLight_m_s;
        break;
      }
    }
    const auto r_sat = satellite_position(sat.sat, epoch.time - Duration::from_seconds(travel_s));
    if (!r_sat) {
      ++st.jump_sats_unknown;
      continue;
    }
    const double change_m = (*r_sat - (r_ecef_m + d_ecef_m)).norm() - (*r_sat - r_ecef_m).norm();
    const std::optional<int> channel = sat.glonass_channel == SatObs::kNoChannel
                                           ? std::nullopt
                                           : std::optional<int>(sat.glonass_channel);
    for (SignalObs& s : sat.view()) {
      if (s.has(SignalObs::kHasCode))
        s.pseudorange_m += change_m;
      if (s.has(SignalObs::kHasPhase)) {
        auto lambda = wavelength_m(sat.sat.system, s.code.band, channel);
        if (lambda.ok())
          s.carrier_cycles += change_m / *lambda;
        else
          s.flags &= static_cast<std::uint8_t>(~SignalObs::kHasPhase);  // no carrier to move
      }
      ++st.jumped_signals;
    }
  }
}

}  // namespace

Result<std::size_t> encode_ionutc(const IonoUtcParams& params, GpsTime time,
                                  std::span<std::uint8_t> out) noexcept {
  using tersus::detail::store;
  if (out.size() < tersus::kOem4HeaderBytes + tersus::kIonUtcBytes + tersus::kOem4CrcBytes) {
    return make_error(Errc::kOverflow, "IONUTC: output buffer of {} bytes too small", out.size());
  }
  auto body = out.subspan(tersus::kOem4HeaderBytes, tersus::kIonUtcBytes);
  std::fill(body.begin(), body.end(), std::uint8_t{0});
  const KlobucharParams k = params.gps_klobuchar.value_or(KlobucharParams{});
  for (std::size_t i = 0; i < 4; ++i) {
    store<double>(body, 8 * i, k.alpha[i]);
    store<double>(body, 32 + 8 * i, k.beta[i]);
  }
  const TimeOffsetParams utc = params.gps_utc.value_or(TimeOffsetParams{});
  const GpsTime ref = params.gps_utc ? utc.reference : time;
  store<std::uint32_t>(body, 64, static_cast<std::uint32_t>(std::max(ref.week(), 0)));
  store<std::uint32_t>(body, 68, static_cast<std::uint32_t>(ref.tow_ns() / 1'000'000'000));
  store<double>(body, 72, utc.a0_s);
  store<double>(body, 80, utc.a1_s_s);
  const LeapSecondParams leap = params.leap_seconds.value_or(LeapSecondParams{});
  store<std::uint32_t>(body, 88, static_cast<std::uint32_t>(leap.wn_lsf));
  store<std::uint32_t>(body, 92, static_cast<std::uint32_t>(leap.dn));
  store<std::int32_t>(body, 96, leap.delta_t_ls);
  store<std::int32_t>(body, 100, leap.delta_t_lsf);
  store<std::uint32_t>(body, 104, 0);
  return tersus::finish_oem4_frame(static_cast<std::uint16_t>(tersus::Oem4MessageId::kIonUtc), time,
                                   tersus::Oem4FrameOptions{}, tersus::kIonUtcBytes, out);
}

Result<ReplayPlan> plan_rinex_replay(const std::string& obs_path,
                                     const std::vector<std::string>& nav_paths,
                                     const RinexReplayOptions& options, RinexReplayStats* stats) {
  RinexReplayStats local;
  RinexReplayStats& st = stats != nullptr ? *stats : local;
  st = RinexReplayStats{};

  // Navigation: every ephemeris of every file, in the order they become due.
  struct Due {
    GpsTime due;
    bool glonass = false;
    std::size_t index = 0;
  };
  NavData nav;
  IonoUtcParams iono;
  for (const std::string& path : nav_paths) {
    auto file = rinex::read_nav_file(path);
    if (!file.ok())
      return file.error().with_context("replay navigation");
    nav.kepler.insert(nav.kepler.end(), file->data.kepler.begin(), file->data.kepler.end());
    nav.glonass.insert(nav.glonass.end(), file->data.glonass.begin(), file->data.glonass.end());
    const IonoUtcParams& p = file->data.iono_utc;
    if (p.gps_klobuchar)
      iono.gps_klobuchar = p.gps_klobuchar;
    if (p.gps_utc)
      iono.gps_utc = p.gps_utc;
    if (p.leap_seconds)
      iono.leap_seconds = p.leap_seconds;
  }
  std::vector<Due> due;
  due.reserve(nav.kepler.size() + nav.glonass.size());
  const auto lookahead = [&](GnssSystem s) {
    return Duration::from_seconds(options.lookahead_s[static_cast<std::size_t>(s)]);
  };
  for (std::size_t i = 0; i < nav.kepler.size(); ++i)
    due.push_back({nav.kepler[i].toe - lookahead(nav.kepler[i].sat.system), false, i});
  for (std::size_t i = 0; i < nav.glonass.size(); ++i)
    due.push_back({nav.glonass[i].toe - lookahead(GnssSystem::kGlonass), true, i});
  // Stable: records of one due time keep their file order (as gici-pos adds them).
  std::stable_sort(due.begin(), due.end(),
                   [](const Due& a, const Due& b) { return a.due < b.due; });

  auto reader = rinex::ObsReader::open(obs_path);
  if (!reader.ok())
    return reader.error().with_context("replay observations");

  // Antenna jumps: the displacement at the file's approximate position.
  Eigen::Vector3d r_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d enu_to_ecef = Eigen::Matrix3d::Identity();
  if (!options.jumps.empty()) {
    const auto& approx = (*reader)->header().station.approx_position_ecef_m;
    if (!approx)
      return make_error(Errc::kInvalidArgument,
                        "{}: no APPROX POSITION XYZ in the header: an antenna jump needs it",
                        obs_path);
    if (!options.satellite_position)
      return make_error(Errc::kInvalidArgument,
                        "{}: an antenna jump needs the satellites' positions", obs_path);
    r_ecef_m = Eigen::Vector3d((*approx)[0], (*approx)[1], (*approx)[2]);
    enu_to_ecef = rotation_ecef_to_enu(ecef_to_geodetic(r_ecef_m)).transpose();
  }

  ReplayPlan plan;
  plan.source = obs_path;
  auto epoch = std::make_unique<ObsEpoch>();
  std::vector<std::uint8_t> frame;
  std::array<std::uint8_t, kEphemerisFrameBytes> eph_frame{};
  std::size_t next_due = 0;
  std::optional<GpsTime> origin = options.origin;
  std::optional<GpsTime> previous;
  std::int64_t last_time_log_s = 0;
  tersus::Oem4FrameOptions frame_options;
  // Late messages: one generator per window; the bursts' times without delay
  // stay increasing, the delays are added on top and the plan put back in
  // time order at the end.
  std::vector<std::mt19937_64> late_generators;
  for (const ReplayLateEpochs& l : options.late)
    late_generators.emplace_back(l.seed);
  std::int64_t last_plain_ns = 0;
  std::vector<std::int64_t> epoch_sent_ns;  // by epoch in time order: its burst's time
  const auto schedule_at = [&](std::int64_t plain_ns, std::int64_t delay_ns) {
    if (!plan.bursts.empty())
      plain_ns = std::max(plain_ns, last_plain_ns);
    last_plain_ns = plain_ns;
    return plain_ns + delay_ns;
  };
  for (;;) {
    if (options.max_epochs != 0 && st.epochs >= options.max_epochs)
      break;
    auto more = (*reader)->read_epoch(*epoch);
    if (!more.ok())
      return more.error().with_context("replay observations");
    if (!*more)
      break;
    if (previous && epoch->time <= *previous) {
      return make_error(Errc::kInvalidArgument,
                        "{}: epoch {:.3f} s GPST does not follow the previous one ({:.3f} s)",
                        obs_path, static_cast<double>(epoch->time.ns()) * 1e-9,
                        static_cast<double>(previous->ns()) * 1e-9);
    }
    previous = epoch->time;
    if (!origin)
      origin = epoch->time;
    if (st.epochs == 0)
      st.first_epoch = epoch->time;
    st.last_epoch = epoch->time;
    ++st.epochs;
    std::int64_t delay_ns = 0;
    for (std::size_t i = 0; i < options.late.size(); ++i) {
      const ReplayLateEpochs& l = options.late[i];
      if (epoch->time < l.begin || epoch->time >= l.end)
        continue;
      std::uniform_int_distribution<std::int64_t> draw(l.min_delay_ns, l.max_delay_ns);
      delay_ns = draw(late_generators[i]);
      ++st.late_epochs;
      st.max_delay_ns = std::max(st.max_delay_ns, delay_ns);
      break;
    }

    // TIME logs for the whole seconds in (previous epoch, this epoch], each its
    // own burst (the PPS message comes before the epoch's logs).
    if (options.time_logs) {
      constexpr std::int64_t kSecond = 1'000'000'000;
      std::int64_t first_s = epoch->time.ns() / kSecond;  // floor: GPS time is positive
      if (st.epochs > 1)
        first_s = last_time_log_s + 1;
      for (std::int64_t s = first_s; s * kSecond <= epoch->time.ns(); ++s) {
        if (s * kSecond < st.first_epoch.ns())
          continue;
        const GpsTime second = GpsTime::from_ns(s * kSecond);
        tersus::Oem4Time time;
        time.time = second;
        time.clock_status = 0;
        const std::size_t offset = plan.bytes.size();
        auto n = tersus::encode_time(time, frame_options, eph_frame);
        if (!n.ok())
          return n.error().with_context("replay TIME");
        plan.bytes.insert(plan.bytes.end(), eph_frame.begin(), eph_frame.begin() + *n);
        ++plan.frames;
        ++frame_options.sequence;
        ++st.time_logs;
        const std::int64_t t_ns = schedule_at(
            options.start_ns + options.time_log_latency_ns + (second - *origin).ns(), delay_ns);
        plan.bursts.push_back({t_ns, offset, plan.bytes.size() - offset});
        if (plan.first_gps_ms < 0)
          plan.first_gps_ms = gps_ms(second);
        plan.last_gps_ms = gps_ms(second);
      }
      last_time_log_s = epoch->time.ns() / kSecond;
    }

    for (const ReplayOutage& o : options.outages) {
      if (epoch->time >= o.begin && epoch->time < o.end) {
        const GpsTime t = epoch->time;
        epoch->clear();
        epoch->time = t;
        ++st.outage_epochs;
        break;
      }
    }
    for (const ReplayPseudorangeBias& b : options.biases) {
      if (epoch->time < b.begin || epoch->time >= b.end)
        continue;
      SatObs* sat = epoch->find(b.sat);
      if (sat == nullptr)
        continue;
      for (SignalObs& s : sat->view()) {
        if ((s.flags & SignalObs::kHasCode) != 0) {
          s.pseudorange_m += b.metres;
          ++st.biased_signals;
        }
      }
    }

    Eigen::Vector3d jump_enu_m = Eigen::Vector3d::Zero();
    for (const ReplayAntennaJump& j : options.jumps) {
      if (epoch->time >= j.begin)
        jump_enu_m += Eigen::Vector3d(j.enu_m[0], j.enu_m[1], j.enu_m[2]);
    }
    if (!jump_enu_m.isZero(0.0))
      displace_antenna(*epoch, r_ecef_m, enu_to_ecef * jump_enu_m, options.satellite_position, st);

    const std::size_t burst_offset = plan.bytes.size();
    const auto append = [&](std::span<const std::uint8_t> bytes) {
      plan.bytes.insert(plan.bytes.end(), bytes.begin(), bytes.end());
      ++plan.frames;
      ++frame_options.sequence;
    };
    if (!st.ionutc && iono.gps_klobuchar) {
      auto n = encode_ionutc(iono, epoch->time, eph_frame);
      if (!n.ok())
        return n.error().with_context("replay IONUTC");
      append(std::span<const std::uint8_t>(eph_frame.data(), *n));
      st.ionutc = true;
    }
    for (; next_due < due.size() && due[next_due].due <= epoch->time; ++next_due) {
      const Due& d = due[next_due];
      bool encodable = true;
      Result<std::size_t> n = std::size_t{0};
      if (d.glonass) {
        n = tersus::encode_gloephemeris(nav.glonass[d.index], epoch->time, frame_options,
                                        eph_frame);
      } else {
        n = encode_ephemeris(nav.kepler[d.index], epoch->time, frame_options, eph_frame, encodable);
      }
      if (!encodable) {
        ++st.ephemerides_not_encoded;
        continue;
      }
      if (!n.ok()) {
        // A value the log cannot hold (e.g. a field out of its range): counted.
        ++st.ephemerides_not_encoded;
        continue;
      }
      append(std::span<const std::uint8_t>(eph_frame.data(), *n));
      ++st.ephemerides;
    }
    // Signals the RANGE log cannot name are left out (the encoder skips them).
    std::uint64_t signals = 0;
    for (std::size_t s = 0; s < epoch->num_sats; ++s)
      signals += epoch->sats[s].num_signals;
    frame.resize(tersus::range_frame_bytes(*epoch));
    auto n = tersus::encode_range(*epoch, frame_options, frame);
    if (n.ok()) {
      append(std::span<const std::uint8_t>(frame.data(), *n));
      const std::uint64_t records = tersus::detail::load<std::uint32_t>(
          std::span<const std::uint8_t>(frame.data(), *n), tersus::kOem4HeaderBytes);
      st.signals += records;
      st.signals_left_out += signals - std::min(signals, records);
    } else if (n.error().code() == Errc::kOutOfRange && signals > 0) {
      ++st.epochs_left_out;
      st.signals_left_out += signals;
    } else if (signals > 0) {
      return n.error().with_context(fmt::format("{}: epoch {:.3f} s GPST", obs_path,
                                                static_cast<double>(epoch->time.ns()) * 1e-9));
    }
    if (plan.bytes.size() == burst_offset)
      continue;
    const std::int64_t t_ns =
        schedule_at(options.start_ns + options.latency_ns + (epoch->time - *origin).ns(), delay_ns);
    if (!options.late.empty())
      epoch_sent_ns.push_back(t_ns);
    plan.bursts.push_back({t_ns, burst_offset, plan.bytes.size() - burst_offset});
    if (plan.first_gps_ms < 0)
      plan.first_gps_ms = gps_ms(epoch->time);
    plan.last_gps_ms = gps_ms(epoch->time);
  }
  st.ephemerides_after_end = due.size() - next_due;
  if (st.late_epochs > 0) {
    // Epochs a newer one overtakes: sent after the earliest of those after them.
    std::int64_t earliest_newer_ns = std::numeric_limits<std::int64_t>::max();
    for (auto it = epoch_sent_ns.rbegin(); it != epoch_sent_ns.rend(); ++it) {
      if (*it > earliest_newer_ns)
        ++st.overtaken_epochs;
      earliest_newer_ns = std::min(earliest_newer_ns, *it);
    }
    put_in_time_order(plan);
  }
  if (st.epochs == 0)
    return make_error(Errc::kInvalidArgument, "{}: no observation epochs", obs_path);
  return plan;
}

}  // namespace gici::replay
