// NTRIP (Networked Transport of RTCM via Internet Protocol) client side, the
// parts without sockets: the request a rover sends and an incremental parser
// of what the caster answers.
//
// Versions (RTCM 10410.1, NTRIP 2.0; NTRIP 1.0 for old casters):
//  - v1: "GET /<mount> HTTP/1.0" with Basic authorisation; the caster answers
//    "ICY 200 OK" and streams the data right after that line, or
//    "SOURCETABLE 200 OK" (unknown mountpoint, the table follows), or
//    "HTTP/1.0 401 Unauthorized".
//  - v2: "GET /<mount> HTTP/1.1" with "Host:" and "Ntrip-Version: Ntrip/2.0";
//    the caster answers "HTTP/1.1 200 OK" with headers, and the data usually
//    in chunked transfer encoding (RFC 9112 section 7.1).
// A rover on a virtual-reference-station mountpoint uploads its NMEA GGA
// position: in the "Ntrip-GGA" request header (v2) or as a line after the
// request (v1), then as raw lines on the same connection.
//
// The parser takes the bytes in chunks of any size (one byte at a time gives
// the same result), never allocates while streaming, and bounds every line.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "gici/core/result.hpp"

namespace gici::ntrip {

enum class Version : std::uint8_t { kV1 = 1, kV2 = 2 };

struct Request {
  std::string host;  // caster host name or address (the Host header)
  std::uint16_t port = 2101;
  std::string mountpoint;  // without the leading '/'
  std::string user;        // empty: no Authorization header
  std::string password;
  Version version = Version::kV2;
  std::string user_agent = "NTRIP gici-fw/0.1";
  std::string gga;  // one GGA sentence "$GP/GNGGA,...*hh" sent with the request; empty: none
};

// RFC 4648 base64 of `bytes` (with '=' padding).
[[nodiscard]] std::string base64_encode(std::string_view bytes);

// The request text, ending with the blank line (and for v1 the GGA line).
// Errors: kInvalidArgument for an empty mountpoint or host, or a field holding
// CR/LF (a header injection).
[[nodiscard]] Result<std::string> build_request(const Request& request);

// What the caster said about the request.
enum class Reply : std::uint8_t {
  kPending,       // status line not complete yet
  kStream,        // ICY 200 OK or HTTP 200: data follows
  kSourceTable,   // SOURCETABLE 200 OK (v1) or HTTP 200 with Content-Type gnss/sourcetable
  kUnauthorized,  // HTTP 401
  kNotFound,      // HTTP 404
  kOtherStatus,   // any other HTTP status (status_code() tells)
};

[[nodiscard]] std::string_view reply_name(Reply reply) noexcept;

class PayloadSink {
 public:
  virtual ~PayloadSink() = default;
  // Stream data (after de-chunking); the span is valid only during the call.
  virtual void on_payload(std::span<const std::uint8_t> bytes) = 0;
};

struct ParserStats {
  std::uint64_t bytes_fed = 0;
  std::uint64_t header_bytes = 0;          // status line, headers, chunk framing
  std::uint64_t payload_bytes = 0;         // handed to the sink
  std::uint64_t chunks = 0;                // chunked encoding: data chunks seen
  std::uint64_t source_table_entries = 0;  // STR; lines of a source table
  std::uint64_t discarded_bytes = 0;       // after an error or a non-stream reply
};

class ResponseParser {
 public:
  static constexpr std::size_t kMaxLineBytes = 1024;
  static constexpr std::uint64_t kMaxChunkBytes = 1u << 24;  // a sane caster sends < 64 KiB
  static constexpr std::size_t kMountListBytes = 160;

  ResponseParser() noexcept = default;

  // Consumes bytes; stream data goes to `sink`. After an error every further
  // byte is discarded and the same error is returned again. Errors (kParse)
  // say what was wrong and at which stream offset: an overlong or malformed
  // status/header line, a bad chunk size line, a chunk without its CRLF.
  Status feed(std::span<const std::uint8_t> bytes, PayloadSink& sink);

  void reset() noexcept;

  [[nodiscard]] Reply reply() const noexcept { return reply_; }
  [[nodiscard]] int status_code() const noexcept { return status_code_; }
  [[nodiscard]] bool chunked() const noexcept { return chunked_; }
  // The chunked stream ended with its zero-size chunk.
  [[nodiscard]] bool finished() const noexcept { return state_ == State::kDone; }
  // The status line as received (without CR LF), cut at kMaxLineBytes.
  [[nodiscard]] std::string_view status_line() const noexcept {
    return {status_line_.data(), status_line_length_};
  }
  // Source table: the first mountpoint names, ", "-separated, cut at kMountListBytes.
  [[nodiscard]] std::string_view source_table_mounts() const noexcept {
    return {mounts_.data(), mounts_length_};
  }
  [[nodiscard]] const ParserStats& stats() const noexcept { return stats_; }

 private:
  enum class State : std::uint8_t {
    kStatusLine,
    kHeaders,
    kBody,          // identity body: everything is payload
    kChunkSize,     // reading "<hex>[;ext]\r\n"
    kChunkData,     // chunk_left_ bytes of payload
    kChunkDataEnd,  // the CRLF after a chunk's data
    kTrailer,       // after the zero-size chunk: trailer lines until a blank one
    kTable,         // a source table body: counted, not payload
    kDone,
    kError,
  };

  // Takes one line (without CR LF) in the states that read lines.
  Status on_line(std::string_view line);
  Status on_status_line(std::string_view line);
  Status on_header(std::string_view line);
  Status on_chunk_size(std::string_view line);
  void on_table_line(std::string_view line);
  Status fail(Error error);

  State state_ = State::kStatusLine;
  Reply reply_ = Reply::kPending;
  int status_code_ = 0;
  bool chunked_ = false;
  bool table_content_ = false;
  std::uint64_t chunk_left_ = 0;
  std::uint8_t chunk_end_seen_ = 0;  // bytes of the CRLF after a chunk seen
  std::uint64_t offset_ = 0;         // stream offset of the next byte
  std::uint64_t line_start_ = 0;     // stream offset of the line being read
  std::array<char, kMaxLineBytes> line_{};
  std::size_t line_length_ = 0;
  bool line_overflow_ = false;
  std::array<char, kMaxLineBytes> status_line_{};
  std::size_t status_line_length_ = 0;
  std::array<char, kMountListBytes> mounts_{};
  std::size_t mounts_length_ = 0;
  Status error_;
  ParserStats stats_;
};

}  // namespace gici::ntrip
