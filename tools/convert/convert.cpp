#include "convert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <tuple>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/drivers/tersus/oem4_framer.hpp"
#include "gici/drivers/tersus/oem4_message_ids.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/rinex/writer.hpp"
#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/rtcm3/framer.hpp"
#include "gici/ubx/decoder.hpp"
#include "gici/ubx/framer.hpp"
#include "gici/ubx/messages.hpp"

namespace gici::convert {
namespace {

constexpr std::size_t kMaxErrorsKept = 10;

Result<std::vector<std::uint8_t>> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kNotFound, "{}: cannot open: {}", path, std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad())
    return make_error(Errc::kIo, "{}: read failed", path);
  return bytes;
}

void note_error(Summary& summary, std::string_view message) {
  if (summary.first_errors.size() < kMaxErrorsKept)
    summary.first_errors.emplace_back(message);
}

// Counts one frame's decode outcome (when `count`: the counting pass).
void count_frame(Summary& summary, std::uint64_t offset, const Status& status, bool count) {
  if (status.ok() || !count)
    return;
  if (status.error().code() == Errc::kUnsupported) {
    ++summary.unsupported;
  } else {
    ++summary.decode_errors;
    note_error(summary, fmt::format("offset {}: {}", offset, status.error().message()));
  }
}

// Collects what a pass over a stream delivers: on the first pass the header
// (observation types, station) and the navigation data; on the second the
// epochs, written as they come.
class Collector {
 public:
  Collector(Summary& summary, rinex::ObsHeader& header, NavData& nav)
      : summary_(summary), header_(header), nav_(nav) {}

  void set_writer(rinex::ObsWriter* writer) { writer_ = writer; }

  void epoch(const ObsEpoch& epoch) {
    if (writer_ == nullptr) {
      rinex::add_observed_types(header_, epoch);
      if (!header_.first_obs)
        header_.first_obs = epoch.time;
      ++summary_.epochs;
      return;
    }
    if (auto written = writer_->write_epoch(epoch); !written) {
      ++write_errors_;
      note_error(summary_, written.error().message());
    }
  }
  void kepler(const KeplerEphemeris& eph) {
    if (writer_ != nullptr)
      return;
    const auto key = std::make_tuple(eph.sat.system, eph.sat.prn, eph.toe.ns(), eph.iode,
                                     static_cast<int>(eph.source));
    if (kepler_seen_.insert(key).second) {
      nav_.kepler.push_back(eph);
      ++summary_.kepler_ephemerides;
    }
  }
  void glonass(const GlonassEphemeris& eph) {
    if (writer_ != nullptr)
      return;
    if (glonass_seen_.insert({eph.sat.prn, eph.toe.ns()}).second) {
      nav_.glonass.push_back(eph);
      ++summary_.glonass_ephemerides;
    }
  }
  void iono_utc(const IonoUtcParams& params) {
    if (writer_ == nullptr)
      nav_.iono_utc = params;
  }
  void position(const std::array<double, 3>& ecef) {
    if (writer_ == nullptr && !header_.station.approx_position_ecef_m)
      header_.station.approx_position_ecef_m = ecef;
  }
  [[nodiscard]] std::uint64_t write_errors() const { return write_errors_; }
  [[nodiscard]] bool writing() const { return writer_ != nullptr; }

 private:
  Summary& summary_;
  rinex::ObsHeader& header_;
  NavData& nav_;
  rinex::ObsWriter* writer_ = nullptr;
  std::uint64_t write_errors_ = 0;
  std::set<std::tuple<GnssSystem, int, std::int64_t, std::int32_t, int>> kepler_seen_;
  std::set<std::pair<int, std::int64_t>> glonass_seen_;
};

// ---- RTCM 3 --------------------------------------------------------------

class RtcmPass final : public rtcm3::FrameSink, public rtcm3::DecoderHandler {
 public:
  RtcmPass(Summary& summary, Collector& collector, GpsTime reference, bool count)
      : summary_(summary), collector_(collector), count_(count), decoder_([&] {
          rtcm3::DecoderConfig config;
          config.reference = reference;
          config.source = "rtcm3";
          return config;
        }()) {}

  void on_frame(const rtcm3::Frame& frame) override {
    if (count_) {
      ++summary_.frames;
      ++summary_.messages[std::to_string(frame.message_number)];
    }
    count_frame(summary_, frame.offset, decoder_.decode(frame.payload, *this), count_);
  }
  void on_drop(const rtcm3::DropEvent& event) override {
    if (!count_)
      return;
    switch (event.reason) {
      case rtcm3::DropReason::kGarbage:
      case rtcm3::DropReason::kReservedBitsSet:
        summary_.garbage_bytes += event.bytes;
        break;
      case rtcm3::DropReason::kCrcMismatch:
        ++summary_.checksum_failures;
        break;
      case rtcm3::DropReason::kTruncated:
        ++summary_.truncated;
        break;
    }
    if (event.reason != rtcm3::DropReason::kGarbage)
      note_error(summary_, rtcm3::describe(event, "rtcm3").message());
  }
  void on_epoch(const ObsEpoch& epoch, const rtcm3::EpochInfo&) override {
    collector_.epoch(epoch);
  }
  void on_kepler_ephemeris(const KeplerEphemeris& eph) override { collector_.kepler(eph); }
  void on_glonass_ephemeris(const GlonassEphemeris& eph) override { collector_.glonass(eph); }
  void on_station_arp(const rtcm3::StationArp& arp) override {
    collector_.position(arp.arp_ecef_m);
  }

  void finish() { decoder_.finish(*this); }

 private:
  Summary& summary_;
  Collector& collector_;
  bool count_;
  rtcm3::Decoder decoder_;
};

void rtcm_pass(std::span<const std::uint8_t> bytes, Summary& summary, Collector& collector,
               GpsTime reference, bool count) {
  RtcmPass pass(summary, collector, reference, count);
  rtcm3::Framer framer;
  framer.feed(bytes, pass);
  framer.finish(pass);
  pass.finish();
}

// ---- NovAtel OEM4 ----------------------------------------------------------

class Oem4Pass final : public drivers::tersus::Oem4Sink, public drivers::tersus::Oem4LogHandler {
 public:
  Oem4Pass(Summary& summary, Collector& collector, bool count)
      : summary_(summary), collector_(collector), count_(count), decoder_(*this) {}

  void on_frame(const drivers::tersus::Oem4Frame& frame) override {
    if (count_) {
      ++summary_.frames;
      const std::uint16_t id = frame.header.message_id;
      const std::string_view name = drivers::tersus::oem4_message_name(id);
      ++summary_.messages[fmt::format("{}({})", name.empty() ? "ID" : name, id)];
    }
    const std::uint64_t failed_before = failed();
    const std::uint64_t skipped_before = skipped();
    decoder_.on_frame(frame);
    if (!count_)
      return;
    if (failed() > failed_before) {
      ++summary_.decode_errors;
      if (decoder_.last_error())
        note_error(summary_,
                   fmt::format("offset {}: {}", frame.offset, decoder_.last_error()->message()));
    } else if (skipped() > skipped_before) {
      ++summary_.unsupported;
    }
  }
  void on_drop(const drivers::tersus::DropEvent& event) override {
    if (!count_)
      return;
    using drivers::tersus::DropReason;
    switch (event.reason) {
      case DropReason::kCrcMismatch:
        ++summary_.checksum_failures;
        break;
      case DropReason::kTruncated:
        ++summary_.truncated;
        break;
      case DropReason::kUnsupportedOem3:
        ++summary_.unsupported;
        break;
      default:
        summary_.garbage_bytes += event.bytes;
        break;
    }
  }
  void on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame&) override {
    collector_.epoch(epoch);
  }
  void on_kepler_ephemeris(const KeplerEphemeris& eph, const drivers::tersus::Oem4Frame&) override {
    collector_.kepler(eph);
  }
  void on_glonass_ephemeris(const GlonassEphemeris& eph,
                            const drivers::tersus::Oem4Frame&) override {
    collector_.glonass(eph);
  }
  void on_iono_utc(const IonoUtcParams& params, const drivers::tersus::Oem4Frame&) override {
    collector_.iono_utc(params);
  }

 private:
  [[nodiscard]] std::uint64_t failed() const {
    std::uint64_t total = 0;
    for (const auto& log : decoder_.stats().per_log)
      total += log.failed;
    return total;
  }
  [[nodiscard]] std::uint64_t skipped() const {
    const auto& stats = decoder_.stats();
    return stats.total_skipped() + stats.responses + stats.not_binary;
  }

  Summary& summary_;
  Collector& collector_;
  bool count_;
  drivers::tersus::Oem4Decoder decoder_;
};

void oem4_pass(std::span<const std::uint8_t> bytes, Summary& summary, Collector& collector,
               bool count) {
  Oem4Pass pass(summary, collector, count);
  drivers::tersus::Oem4Framer framer;
  framer.feed(bytes, pass);
  framer.finish(pass);
}

// ---- u-blox UBX --------------------------------------------------------------

std::string ubx_name(std::uint8_t msg_class, std::uint8_t msg_id) {
  const std::uint16_t key = ubx::message_key(msg_class, msg_id);
  if (key == ubx::kRxmRawx)
    return "RXM-RAWX";
  if (key == ubx::kRxmSfrbx)
    return "RXM-SFRBX";
  if (key == ubx::kRxmRaw)
    return "RXM-RAW";
  if (key == ubx::kRxmSfrb)
    return "RXM-SFRB";
  if (key == ubx::kNavPvt)
    return "NAV-PVT";
  if (key == ubx::kTimTp)
    return "TIM-TP";
  return fmt::format("0x{:02X}-0x{:02X}", msg_class, msg_id);
}

class UbxPass final : public ubx::FrameSink, public ubx::Handler {
 public:
  UbxPass(Summary& summary, Collector& collector, bool count)
      : summary_(summary), collector_(collector), count_(count), decoder_(*this) {}

  void on_frame(const ubx::Frame& frame) override {
    if (count_) {
      ++summary_.frames;
      ++summary_.messages[ubx_name(frame.msg_class, frame.msg_id)];
    }
    count_frame(summary_, frame.offset, decoder_.decode(frame), count_);
  }
  void on_drop(const ubx::DropEvent& event) override {
    if (!count_)
      return;
    switch (event.reason) {
      case ubx::DropReason::kChecksum:
        ++summary_.checksum_failures;
        break;
      case ubx::DropReason::kTruncated:
        ++summary_.truncated;
        break;
      default:
        summary_.garbage_bytes += event.bytes;
        break;
    }
  }
  void on_epoch(const ObsEpoch& epoch) override { collector_.epoch(epoch); }
  void on_kepler_ephemeris(const KeplerEphemeris& eph) override { collector_.kepler(eph); }
  void on_iono_utc(const IonoUtcParams& params) override { collector_.iono_utc(params); }

 private:
  Summary& summary_;
  Collector& collector_;
  bool count_;
  ubx::Decoder decoder_;
};

void ubx_pass(std::span<const std::uint8_t> bytes, Summary& summary, Collector& collector,
              bool count) {
  UbxPass pass(summary, collector, count);
  ubx::Framer framer;
  framer.feed(bytes, pass);
  framer.finish(pass);
}

// ---- stream -> RINEX ----------------------------------------------------------

Status stream_to_rinex(const Options& options, std::span<const std::uint8_t> bytes,
                       Summary& summary) {
  rinex::ObsHeader header;
  header.version = 3.04;
  header.system = 'M';
  header.signal_strength_unit = "DBHZ";
  NavData nav;
  Collector collector(summary, header, nav);
  const auto pass = [&](bool count) {
    switch (summary.format) {
      case Format::kRtcm3:
        rtcm_pass(bytes, summary, collector, *options.reference, count);
        break;
      case Format::kOem4:
        oem4_pass(bytes, summary, collector, count);
        break;
      case Format::kUbx:
        ubx_pass(bytes, summary, collector, count);
        break;
      default:
        break;
    }
  };
  pass(true);
  if (!options.obs_out.empty()) {
    if (summary.epochs == 0)
      return make_error(Errc::kNotFound, "{}: no observation epoch decoded; {} not written",
                        options.input, options.obs_out);
    auto writer = rinex::ObsWriter::create(options.obs_out, header);
    if (!writer)
      return writer.error();
    collector.set_writer(writer.value().get());
    pass(false);
    GICI_RETURN_IF_ERROR(writer.value()->close());
    if (collector.write_errors() > 0)
      return make_error(Errc::kIo, "{}: {} epochs could not be written (first: {})",
                        options.obs_out, collector.write_errors(),
                        summary.first_errors.empty() ? "" : summary.first_errors.back());
  }
  if (!options.nav_out.empty())
    GICI_RETURN_IF_ERROR(rinex::write_nav_file(options.nav_out, nav));
  return {};
}

// ---- RINEX -> RINEX / RTCM -------------------------------------------------------

class FileSink final : public rtcm3::MsmSink {
 public:
  FileSink(std::FILE* file, Summary& summary) : file_(file), summary_(summary) {}
  void on_message(std::span<const std::uint8_t> payload) override { write(payload); }
  void write(std::span<const std::uint8_t> payload) {
    std::array<std::uint8_t, rtcm3::kMaxFrameBytes> frame{};
    auto length = rtcm3::frame_message(payload, frame);
    if (!length) {
      ++failed_;
      return;
    }
    if (std::fwrite(frame.data(), 1, length.value(), file_) != length.value())
      ++failed_;
    ++summary_.rtcm_messages;
    summary_.rtcm_bytes += length.value();
    const unsigned number =
        payload.size() >= 2 ? (unsigned{payload[0]} << 4) | (unsigned{payload[1]} >> 4) : 0;
    ++summary_.rtcm_written[std::to_string(number)];
  }
  std::uint64_t failed_ = 0;

 private:
  std::FILE* file_;
  Summary& summary_;
};

std::uint16_t kepler_message_number(const KeplerEphemeris& eph) {
  switch (eph.sat.system) {
    case GnssSystem::kGps:
      return 1019;
    case GnssSystem::kQzss:
      return 1044;
    case GnssSystem::kBeidou:
      return 1042;
    case GnssSystem::kGalileo:
      return eph.source == NavSource::kGalileoFnav ? 1045 : 1046;
    default:
      return 0;
  }
}

Status rinex_input(const Options& options, Summary& summary) {
  auto reader = rinex::ObsReader::open(options.input);
  if (!reader)
    return reader.error();
  rinex::ObsReader& in = *reader.value();

  std::unique_ptr<rinex::ObsWriter> writer;
  if (!options.obs_out.empty()) {
    rinex::ObsHeader header = in.header();
    header.version = 3.04;
    auto created = rinex::ObsWriter::create(options.obs_out, header);
    if (!created)
      return created.error();
    writer = std::move(created.value());
  }
  std::FILE* rtcm = nullptr;
  std::unique_ptr<FileSink> sink;
  std::unique_ptr<rtcm3::MsmEncoder> encoder;
  rtcm3::StationArp arp;
  const bool have_position = in.header().station.approx_position_ecef_m.has_value();
  if (!options.rtcm_out.empty()) {
    rtcm = std::fopen(options.rtcm_out.c_str(), "wb");
    if (rtcm == nullptr)
      return make_error(Errc::kIo, "{}: cannot create: {}", options.rtcm_out, std::strerror(errno));
    sink = std::make_unique<FileSink>(rtcm, summary);
    rtcm3::MsmEncoderConfig config;
    config.station_id = options.station_id;
    config.msm_type = options.msm;
    encoder = std::make_unique<rtcm3::MsmEncoder>(config);
    arp.message_number = 1005;
    arp.station_id = options.station_id;
    arp.gps = arp.glonass = arp.galileo = true;
    if (have_position)
      arp.arp_ecef_m = *in.header().station.approx_position_ecef_m;
    if (!options.nav_in.empty()) {
      auto nav = rinex::read_nav_file(options.nav_in);
      if (!nav)
        return nav.error();
      rtcm3::EncodedMessage message;
      for (const KeplerEphemeris& eph : nav.value().data.kepler) {
        const std::uint16_t number = kepler_message_number(eph);
        if (number == 0)
          continue;
        if (auto encoded = rtcm3::encode_kepler_ephemeris(eph, number, message); encoded) {
          sink->write(message.payload());
          ++summary.kepler_ephemerides;
        } else {
          note_error(summary, encoded.error().message());
        }
      }
      for (const GlonassEphemeris& eph : nav.value().data.glonass) {
        if (auto encoded = rtcm3::encode_glonass_ephemeris(eph, message); encoded) {
          sink->write(message.payload());
          ++summary.glonass_ephemerides;
        } else {
          note_error(summary, encoded.error().message());
        }
      }
    }
  }
  const auto close_rtcm = [&] {
    if (rtcm != nullptr)
      std::fclose(rtcm);
    rtcm = nullptr;
  };

  auto epoch = std::make_unique<ObsEpoch>();
  for (;;) {
    auto more = in.read_epoch(*epoch);
    if (!more) {
      close_rtcm();
      return more.error();
    }
    if (!more.value())
      break;
    ++summary.epochs;
    if (writer) {
      if (auto written = writer->write_epoch(*epoch); !written) {
        close_rtcm();
        return written.error();
      }
    }
    if (encoder) {
      if (have_position && options.arp_every > 0 &&
          (summary.epochs - 1) % static_cast<std::uint64_t>(options.arp_every) == 0) {
        rtcm3::EncodedMessage message;
        if (auto encoded = rtcm3::encode_station_arp(arp, message); encoded)
          sink->write(message.payload());
      }
      if (auto encoded = encoder->encode(*epoch, *sink); !encoded) {
        ++summary.decode_errors;
        note_error(summary, encoded.error().message());
      }
    }
  }
  summary.frames = summary.epochs;
  if (writer)
    GICI_RETURN_IF_ERROR(writer->close());
  const std::uint64_t failed = sink ? sink->failed_ : 0;
  if (rtcm != nullptr && std::fclose(rtcm) != 0) {
    rtcm = nullptr;
    return make_error(Errc::kIo, "{}: write failed", options.rtcm_out);
  }
  if (failed > 0)
    return make_error(Errc::kIo, "{}: {} messages could not be written", options.rtcm_out, failed);
  if (!options.nav_out.empty()) {
    if (options.nav_in.empty())
      return make_error(Errc::kInvalidArgument,
                        "a navigation output from RINEX observations needs --nav NAV input");
    auto nav = rinex::read_nav_file(options.nav_in);
    if (!nav)
      return nav.error();
    GICI_RETURN_IF_ERROR(rinex::write_nav_file(options.nav_out, nav.value().data));
  }
  return {};
}

}  // namespace

std::string_view format_name(Format format) noexcept {
  switch (format) {
    case Format::kAuto:
      return "auto";
    case Format::kRtcm3:
      return "rtcm3";
    case Format::kOem4:
      return "oem4";
    case Format::kUbx:
      return "ubx";
    case Format::kRinex:
      return "rinex";
  }
  return "?";
}

Result<Format> parse_format(std::string_view name) {
  for (Format f : {Format::kAuto, Format::kRtcm3, Format::kOem4, Format::kUbx, Format::kRinex}) {
    if (name == format_name(f))
      return f;
  }
  if (name == "novatel" || name == "tersus")
    return Format::kOem4;
  return make_error(Errc::kInvalidArgument,
                    "unknown input format \"{}\" (auto, rtcm3, oem4, ubx, rinex)", name);
}

Format detect_format(std::span<const std::uint8_t> head) {
  if (head.size() >= 2 && head[0] == 0x1F && head[1] == 0x8B)
    return Format::kRinex;  // gzip: the text readers inflate it (RINEX/CRINEX)
  const std::string_view text(reinterpret_cast<const char*>(head.data()),
                              std::min<std::size_t>(head.size(), 160));
  if (text.find("RINEX VERSION / TYPE") != std::string_view::npos ||
      text.find("CRINEX VERS   / TYPE") != std::string_view::npos)
    return Format::kRinex;
  const std::size_t limit = std::min<std::size_t>(head.size(), 4096);
  for (std::size_t i = 0; i + 2 < limit; ++i) {
    if (head[i] == 0xAA && head[i + 1] == 0x44 && head[i + 2] == 0x12)
      return Format::kOem4;
    if (head[i] == 0xB5 && head[i + 1] == 0x62)
      return Format::kUbx;
    if (head[i] == 0xD3 && (head[i + 1] & 0xFC) == 0 && i + 5 < limit) {
      // A plausible RTCM 3 frame: a message number of a known range follows.
      const unsigned number = (unsigned{head[i + 3]} << 4) | (unsigned{head[i + 4]} >> 4);
      if (number >= 1001 && number <= 4095)
        return Format::kRtcm3;
    }
  }
  return Format::kAuto;
}

Result<Summary> run(const Options& options) {
  Summary summary;
  if (options.obs_out.empty() && options.nav_out.empty() && options.rtcm_out.empty())
    return make_error(Errc::kInvalidArgument,
                      "nothing to write: give -o OBS, -n NAV or --rtcm OUT");
  if (options.msm != 4 && options.msm != 7)
    return make_error(Errc::kInvalidArgument, "--msm must be 4 or 7, not {}", options.msm);
  auto bytes = read_file(options.input);
  if (!bytes)
    return bytes.error();
  summary.bytes = bytes.value().size();
  summary.format = options.format;
  if (summary.format == Format::kAuto) {
    summary.format = detect_format(bytes.value());
    if (summary.format == Format::kAuto)
      return make_error(Errc::kUnsupported,
                        "{}: format not recognised from its first bytes; give --format",
                        options.input);
  }
  if (summary.format == Format::kRinex) {
    bytes.value().clear();
    bytes.value().shrink_to_fit();
    GICI_RETURN_IF_ERROR(rinex_input(options, summary));
    return summary;
  }
  if (!options.rtcm_out.empty())
    return make_error(Errc::kInvalidArgument,
                      "--rtcm output is made from RINEX observations; {} is {}", options.input,
                      format_name(summary.format));
  if (summary.format == Format::kRtcm3 && !options.reference)
    return make_error(Errc::kInvalidArgument,
                      "{}: RTCM 3 carries only the time of week; give --time YYYY-MM-DD[THH:MM:SS] "
                      "near the data",
                      options.input);
  GICI_RETURN_IF_ERROR(stream_to_rinex(options, bytes.value(), summary));
  return summary;
}

std::string summary_text(const Summary& s) {
  std::string out =
      fmt::format("format {}: {} bytes, {} frames", format_name(s.format), s.bytes, s.frames);
  out += fmt::format(
      "\n  checksum failures {}, garbage bytes {}, truncated frames {}, decode errors {}, "
      "unsupported {}",
      s.checksum_failures, s.garbage_bytes, s.truncated, s.decode_errors, s.unsupported);
  out += fmt::format("\n  epochs {}, ephemerides {} Kepler + {} GLONASS", s.epochs,
                     s.kepler_ephemerides, s.glonass_ephemerides);
  if (!s.messages.empty()) {
    out += "\n  messages:";
    for (const auto& [name, count] : s.messages)
      out += fmt::format(" {} x{}", name, count);
  }
  if (s.rtcm_messages > 0) {
    out += fmt::format("\n  RTCM 3 written: {} messages, {} bytes:", s.rtcm_messages, s.rtcm_bytes);
    for (const auto& [name, count] : s.rtcm_written)
      out += fmt::format(" {} x{}", name, count);
  }
  for (const std::string& e : s.first_errors)
    out += "\n  error: " + e;
  out += "\n";
  return out;
}

namespace {
std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string json_counts(const std::map<std::string, std::uint64_t>& counts) {
  std::string out = "{";
  bool first = true;
  for (const auto& [name, count] : counts) {
    out += fmt::format("{}{}: {}", first ? "" : ", ", json_string(name), count);
    first = false;
  }
  return out + "}";
}
}  // namespace

std::string summary_json(const Summary& s) {
  std::string errors = "[";
  for (std::size_t i = 0; i < s.first_errors.size(); ++i)
    errors += (i > 0 ? ", " : "") + json_string(s.first_errors[i]);
  errors += "]";
  return fmt::format(
      "{{\"format\": \"{}\", \"bytes\": {}, \"frames\": {}, \"checksum_failures\": {}, "
      "\"garbage_bytes\": {}, \"truncated\": {}, \"decode_errors\": {}, \"unsupported\": {}, "
      "\"epochs\": {}, \"kepler_ephemerides\": {}, \"glonass_ephemerides\": {}, "
      "\"messages\": {}, \"rtcm_messages\": {}, \"rtcm_bytes\": {}, \"rtcm_written\": {}, "
      "\"errors\": {}}}\n",
      format_name(s.format), s.bytes, s.frames, s.checksum_failures, s.garbage_bytes, s.truncated,
      s.decode_errors, s.unsupported, s.epochs, s.kepler_ephemerides, s.glonass_ephemerides,
      json_counts(s.messages), s.rtcm_messages, s.rtcm_bytes, json_counts(s.rtcm_written), errors);
}

}  // namespace gici::convert
