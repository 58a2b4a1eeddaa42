// RTCM 3 encoders: MSM4 / MSM7 from an ObsEpoch, 1005/1006, and the
// ephemerides 1019, 1020, 1042, 1044, 1045, 1046, so that observations and
// navigation data (e.g. read from RINEX) can be streamed as a reference
// receiver would send them. Nothing here allocates.
//
// Every value is rounded to the resolution of its data field; a value that
// does not fit its field is an error (kOutOfRange, naming the message and the
// field), never a silently wrapped number.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/core/result.hpp"
#include "gici/rtcm3/framer.hpp"
#include "gici/rtcm3/messages.hpp"
#include "gici/rtcm3/ssr.hpp"

namespace gici::rtcm3 {

// One message payload.
struct EncodedMessage {
  std::array<std::uint8_t, kMaxPayloadBytes> bytes{};
  std::size_t size = 0;
  [[nodiscard]] std::span<const std::uint8_t> payload() const noexcept {
    return {bytes.data(), size};
  }
};

// Preamble, length, payload and CRC-24Q into `out` (at least payload + 6
// bytes); returns the frame length.
Result<std::size_t> frame_message(std::span<const std::uint8_t> payload,
                                  std::span<std::uint8_t> out) noexcept;

Status encode_station_arp(const StationArp& arp, EncodedMessage& out) noexcept;

// message_number: 1019 (GPS), 1042 (BeiDou), 1044 (QZSS), 1045 (Galileo
// F/NAV) or 1046 (Galileo I/NAV); the ephemeris' satellite must belong to it.
// The week field is taken from toe (GPS/QZSS week mod 1024, BDT week mod
// 8192, GST week mod 4096).
Status encode_kepler_ephemeris(const KeplerEphemeris& eph, std::uint16_t message_number,
                               EncodedMessage& out) noexcept;
Status encode_glonass_ephemeris(const GlonassEphemeris& eph, EncodedMessage& out) noexcept;

// One SSR message (ssr.hpp): header.message_number 1057-1068 / 1240-1263,
// or 4076 with header.igs_message_number; header.kind and header.system must
// be those of the number, every satellite of that system. Written from the
// header: the epoch (header.epoch, not epoch_s: GPS time of week, GLONASS
// time of day, BDT time of week, whole seconds), the update interval
// (update_interval_s, one of DF391's values), the flags, IOD SSR, provider
// and solution; per satellite the fields of the kind at the resolutions
// decode_ssr() reads (orbit 0.1/0.4/0.4 mm and 0.001/0.004/0.004 mm/s, clock
// 0.1 mm, 0.001 mm/s, 0.00002 mm/s^2, code bias 0.01 m). A value outside its
// field, a code without an SSR signal identifier or a satellite ID outside
// the field is kOutOfRange naming the field.
Status encode_ssr(const SsrMessage& message, EncodedMessage& out) noexcept;

class MsmSink {
 public:
  virtual ~MsmSink() = default;
  virtual void on_message(std::span<const std::uint8_t> payload) = 0;
};

struct MsmEncoderConfig {
  std::uint16_t station_id = 0;
  int msm_type = 7;  // 4 or 7
  std::uint8_t iods = 0;
};

struct MsmEncoderStats {
  std::uint64_t epochs = 0;
  std::uint64_t messages = 0;
  std::uint64_t cells = 0;
  std::uint64_t skipped_signals = 0;     // codes without an MSM signal ID, NavIC
  std::uint64_t invalid_values = 0;      // a value outside its field: sent as invalid
  std::uint64_t cycle_realignments = 0;  // phase shifted by whole cycles (lock restarted)
};

// Encodes epochs as MSM4 or MSM7, one or more messages per system (each at
// most 64 cells), in system order GPS, GLONASS, Galileo, SBAS, QZSS, BeiDou;
// the multiple-message bit is set on all but the epoch's last message.
//
// Carrier phase: MSM carries phase range relative to the satellite's rough
// range within +-2^-8 ms (about 1171 m). A phase farther from the pseudorange
// (e.g. a RINEX phase with an arbitrary integer) is shifted by a whole number
// of cycles chosen when its lock starts and kept while lock lasts; a new
// shift restarts the lock time, so a decoder sees a loss of lock there.
// Lock time: SignalObs::lock_time_s when given, otherwise the time since the
// encoder first saw the signal without a loss-of-lock flag in consecutive
// epochs.
class MsmEncoder {
 public:
  explicit MsmEncoder(const MsmEncoderConfig& config) noexcept;
  Status encode(const ObsEpoch& epoch, MsmSink& sink) noexcept;
  [[nodiscard]] const MsmEncoderStats& stats() const noexcept { return stats_; }

 private:
  struct Track {
    SignalCode code;
    bool used = false;
    bool has_offset = false;
    double cycle_offset = 0.0;
    std::int64_t lock_start_ns = 0;
    std::int64_t last_ns = 0;
  };
  struct SatTracks {
    std::array<Track, kMaxSignalsPerSat> signals{};
  };
  Track& track(SatId sat, SignalCode code) noexcept;
  Status encode_system(const ObsEpoch& epoch, GnssSystem system, bool last_system,
                       MsmSink& sink) noexcept;

  MsmEncoderConfig config_;
  MsmEncoderStats stats_;
  std::int64_t previous_epoch_ns_ = 0;
  bool has_previous_ = false;
  std::array<SatTracks, kMaxSatellites> tracks_{};
  EncodedMessage message_;
};

}  // namespace gici::rtcm3
