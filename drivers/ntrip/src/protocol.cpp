#include "gici/ntrip/protocol.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>

namespace gici::ntrip {
namespace {

constexpr char kBase64Alphabet[] =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

bool has_line_break(std::string_view text) {
  return text.find_first_of("\r\n") != std::string_view::npos;
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size())
    return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (lower(a[i]) != lower(b[i]))
      return false;
  }
  return true;
}

bool icontains(std::string_view haystack, std::string_view needle) {
  if (needle.size() > haystack.size())
    return false;
  for (std::size_t i = 0; i + needle.size() <= haystack.size(); ++i) {
    if (iequals(haystack.substr(i, needle.size()), needle))
      return true;
  }
  return false;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t'))
    text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t'))
    text.remove_suffix(1);
  return text;
}

// Printable form of a line for an error message.
std::string_view shown(std::string_view line) {
  return line.substr(0, 60);
}

}  // namespace

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t v = (std::uint32_t{static_cast<std::uint8_t>(bytes[i])} << 16) |
                            (std::uint32_t{static_cast<std::uint8_t>(bytes[i + 1])} << 8) |
                            std::uint32_t{static_cast<std::uint8_t>(bytes[i + 2])};
    out.push_back(kBase64Alphabet[(v >> 18) & 63]);
    out.push_back(kBase64Alphabet[(v >> 12) & 63]);
    out.push_back(kBase64Alphabet[(v >> 6) & 63]);
    out.push_back(kBase64Alphabet[v & 63]);
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t v = std::uint32_t{static_cast<std::uint8_t>(bytes[i])} << 16;
    if (rest == 2)
      v |= std::uint32_t{static_cast<std::uint8_t>(bytes[i + 1])} << 8;
    out.push_back(kBase64Alphabet[(v >> 18) & 63]);
    out.push_back(kBase64Alphabet[(v >> 12) & 63]);
    out.push_back(rest == 2 ? kBase64Alphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

Result<std::string> build_request(const Request& request) {
  if (request.host.empty())
    return make_error(Errc::kInvalidArgument, "ntrip: no caster host given");
  if (request.mountpoint.empty())
    return make_error(Errc::kInvalidArgument, "ntrip: no mountpoint given for {}", request.host);
  for (const std::string_view field :
       {std::string_view(request.host), std::string_view(request.mountpoint),
        std::string_view(request.user), std::string_view(request.password),
        std::string_view(request.user_agent), std::string_view(request.gga)}) {
    if (has_line_break(field))
      return make_error(Errc::kInvalidArgument,
                        "ntrip: a request field holds a line break (\"{}\")", shown(field));
  }
  if (request.mountpoint.find(' ') != std::string::npos)
    return make_error(Errc::kInvalidArgument, "ntrip: mountpoint \"{}\" holds a space",
                      request.mountpoint);
  std::string text;
  const bool v2 = request.version == Version::kV2;
  text += "GET /" + request.mountpoint + (v2 ? " HTTP/1.1\r\n" : " HTTP/1.0\r\n");
  if (v2) {
    text += "Host: " + request.host + ":" + std::to_string(request.port) + "\r\n";
    text += "Ntrip-Version: Ntrip/2.0\r\n";
  }
  text += "User-Agent: " + request.user_agent + "\r\n";
  if (!request.user.empty() || !request.password.empty())
    text += "Authorization: Basic " + base64_encode(request.user + ":" + request.password) + "\r\n";
  if (v2 && !request.gga.empty())
    text += "Ntrip-GGA: " + request.gga + "\r\n";
  if (v2)
    text += "Connection: close\r\n";
  text += "\r\n";
  if (!v2 && !request.gga.empty())
    text += request.gga + "\r\n";
  return text;
}

std::string_view reply_name(Reply reply) noexcept {
  switch (reply) {
    case Reply::kPending:
      return "pending";
    case Reply::kStream:
      return "stream";
    case Reply::kSourceTable:
      return "source table";
    case Reply::kUnauthorized:
      return "unauthorized";
    case Reply::kNotFound:
      return "not found";
    case Reply::kOtherStatus:
      return "other status";
  }
  return "unknown";
}

void ResponseParser::reset() noexcept {
  *this = ResponseParser();
}

Status ResponseParser::fail(Error error) {
  state_ = State::kError;
  error_ = Status(error);
  return error_;
}

Status ResponseParser::feed(std::span<const std::uint8_t> bytes, PayloadSink& sink) {
  stats_.bytes_fed += bytes.size();
  std::size_t i = 0;
  // After an error the rest of this call's bytes is discarded (and counted).
  const auto discard_rest = [&](Status status) {
    stats_.discarded_bytes += bytes.size() - i;
    offset_ += bytes.size() - i;
    return status;
  };
  while (i < bytes.size()) {
    switch (state_) {
      case State::kError:
      case State::kDone:
        stats_.discarded_bytes += bytes.size() - i;
        offset_ += bytes.size() - i;
        return state_ == State::kError ? error_ : Status{};
      case State::kBody: {
        const auto rest = bytes.subspan(i);
        stats_.payload_bytes += rest.size();
        offset_ += rest.size();
        sink.on_payload(rest);
        return {};
      }
      case State::kChunkData: {
        const std::size_t take =
            static_cast<std::size_t>(std::min<std::uint64_t>(chunk_left_, bytes.size() - i));
        stats_.payload_bytes += take;
        offset_ += take;
        chunk_left_ -= take;
        sink.on_payload(bytes.subspan(i, take));
        i += take;
        if (chunk_left_ == 0) {
          state_ = State::kChunkDataEnd;
          chunk_end_seen_ = 0;
        }
        break;
      }
      case State::kChunkDataEnd: {
        const char c = static_cast<char>(bytes[i]);
        const char want = chunk_end_seen_ == 0 ? '\r' : '\n';
        if (c != want) {
          return discard_rest(fail(make_error(
              Errc::kParse, "ntrip: chunk data not followed by CR LF at offset {}", offset_)));
        }
        ++stats_.header_bytes;
        ++offset_;
        ++i;
        if (++chunk_end_seen_ == 2)
          state_ = State::kChunkSize;
        break;
      }
      default: {  // line-oriented states
        const char c = static_cast<char>(bytes[i]);
        if (line_length_ == 0 && !line_overflow_)
          line_start_ = offset_;
        ++i;
        ++offset_;
        if (state_ == State::kTable) {
          ++stats_.discarded_bytes;
        } else {
          ++stats_.header_bytes;
        }
        if (c == '\n') {
          std::string_view line(line_.data(), line_length_);
          if (!line.empty() && line.back() == '\r')
            line.remove_suffix(1);
          const bool overflow = line_overflow_;
          line_length_ = 0;
          line_overflow_ = false;
          if (overflow && state_ != State::kTable) {
            return discard_rest(fail(
                make_error(Errc::kParse, "ntrip: response line longer than {} bytes at offset {}",
                           kMaxLineBytes, line_start_)));
          }
          if (auto status = on_line(line); !status)
            return discard_rest(status);
          // A v1 "ICY 200 OK" has no headers: data follows the status line.
          continue;
        }
        if (line_length_ < kMaxLineBytes) {
          line_[line_length_++] = c;
        } else {
          line_overflow_ = true;
        }
        break;
      }
    }
  }
  return {};
}

Status ResponseParser::on_line(std::string_view line) {
  switch (state_) {
    case State::kStatusLine:
      return on_status_line(line);
    case State::kHeaders:
      return on_header(line);
    case State::kChunkSize:
      return on_chunk_size(line);
    case State::kTrailer:
      if (line.empty())
        state_ = State::kDone;
      return {};
    case State::kTable:
      on_table_line(line);
      return {};
    default:
      return make_error(Errc::kInternal, "ntrip: line in a non-line state");
  }
}

Status ResponseParser::on_status_line(std::string_view line) {
  status_line_length_ = std::min(line.size(), status_line_.size());
  std::memcpy(status_line_.data(), line.data(), status_line_length_);
  if (line.starts_with("ICY 200")) {
    reply_ = Reply::kStream;
    status_code_ = 200;
    state_ = State::kBody;
    return {};
  }
  if (line.starts_with("SOURCETABLE 200")) {
    reply_ = Reply::kSourceTable;
    status_code_ = 200;
    table_content_ = true;
    state_ = State::kHeaders;  // v1 tables carry Content-Type/Length headers
    return {};
  }
  if (!line.starts_with("HTTP/1.")) {
    return fail(
        make_error(Errc::kParse, "ntrip: not an NTRIP/HTTP status line: \"{}\"", shown(line)));
  }
  const std::size_t space = line.find(' ');
  int code = 0;
  if (space == std::string_view::npos || line.size() < space + 4 ||
      std::from_chars(line.data() + space + 1, line.data() + space + 4, code).ec != std::errc{} ||
      code < 100 || code > 599) {
    return fail(
        make_error(Errc::kParse, "ntrip: status line without a status code: \"{}\"", shown(line)));
  }
  status_code_ = code;
  if (code == 200) {
    reply_ = Reply::kStream;
  } else if (code == 401) {
    reply_ = Reply::kUnauthorized;
  } else if (code == 404) {
    reply_ = Reply::kNotFound;
  } else {
    reply_ = Reply::kOtherStatus;
  }
  state_ = State::kHeaders;
  return {};
}

Status ResponseParser::on_header(std::string_view line) {
  if (line.empty()) {
    if (reply_ == Reply::kStream && table_content_)
      reply_ = Reply::kSourceTable;
    if (reply_ == Reply::kSourceTable) {
      state_ = State::kTable;
    } else if (reply_ != Reply::kStream) {
      state_ = State::kDone;  // an error page: nothing in it is data
    } else {
      state_ = chunked_ ? State::kChunkSize : State::kBody;
    }
    return {};
  }
  const std::size_t colon = line.find(':');
  if (colon == std::string_view::npos) {
    return fail(make_error(Errc::kParse, "ntrip: header line without ':' at offset {}: \"{}\"",
                           line_start_, shown(line)));
  }
  const std::string_view name = trim(line.substr(0, colon));
  const std::string_view value = trim(line.substr(colon + 1));
  if (iequals(name, "Transfer-Encoding") && icontains(value, "chunked"))
    chunked_ = true;
  if (iequals(name, "Content-Type") && icontains(value, "sourcetable"))
    table_content_ = true;
  return {};
}

Status ResponseParser::on_chunk_size(std::string_view line) {
  std::string_view digits = line.substr(0, line.find(';'));
  digits = trim(digits);
  std::uint64_t size = 0;
  const auto parsed = std::from_chars(digits.data(), digits.data() + digits.size(), size, 16);
  if (digits.empty() || parsed.ec != std::errc{} || parsed.ptr != digits.data() + digits.size()) {
    return fail(make_error(Errc::kParse, "ntrip: bad chunk size line at offset {}: \"{}\"",
                           line_start_, shown(line)));
  }
  if (size > kMaxChunkBytes) {
    return fail(make_error(Errc::kParse, "ntrip: chunk of {} bytes at offset {} exceeds {} bytes",
                           size, line_start_, kMaxChunkBytes));
  }
  if (size == 0) {
    state_ = State::kTrailer;
    return {};
  }
  ++stats_.chunks;
  chunk_left_ = size;
  state_ = State::kChunkData;
  return {};
}

void ResponseParser::on_table_line(std::string_view line) {
  if (line.starts_with("ENDSOURCETABLE")) {
    state_ = State::kDone;
    return;
  }
  if (!line.starts_with("STR;"))
    return;
  ++stats_.source_table_entries;
  std::string_view mount = line.substr(4);
  mount = mount.substr(0, mount.find(';'));
  const std::size_t need = mount.size() + (mounts_length_ > 0 ? 2 : 0);
  if (mounts_length_ + need > mounts_.size())
    return;
  if (mounts_length_ > 0) {
    mounts_[mounts_length_++] = ',';
    mounts_[mounts_length_++] = ' ';
  }
  std::memcpy(mounts_.data() + mounts_length_, mount.data(), mount.size());
  mounts_length_ += mount.size();
}

}  // namespace gici::ntrip
