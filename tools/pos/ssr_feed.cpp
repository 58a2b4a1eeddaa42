#include "ssr_feed.hpp"

#include <fstream>
#include <iterator>

#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/framer.hpp"

namespace gici::pos {

struct SsrFeed::Source : rtcm3::FrameSink, rtcm3::DecoderHandler {
  std::string path;
  std::vector<std::uint8_t> bytes;
  std::size_t offset = 0;
  rtcm3::Framer framer;
  std::unique_ptr<rtcm3::Decoder> decoder;
  std::unique_ptr<SsrMessage> pending = std::make_unique<SsrMessage>();
  bool has_pending = false;
  SsrFeedCounts counts;

  void on_frame(const rtcm3::Frame& f) override {
    const Status s = decoder->decode(f.payload, *this);
    if (!s.ok() && s.error().code() != Errc::kUnsupported) {
      if (counts.decode_errors++ == 0)
        counts.first_error = s.error().message();
    }
  }
  void on_ssr(const SsrMessage& m) override {
    *pending = m;
    has_pending = true;
  }
  // Feeds the next frame (or one byte of garbage) to the framer.
  void step() {
    std::size_t n = 1;
    if (bytes[offset] == 0xD3 && offset + 3 <= bytes.size()) {
      const std::size_t length = ((bytes[offset + 1] & 3u) << 8) | bytes[offset + 2];
      n = std::min(length + 6, bytes.size() - offset);
    }
    framer.feed(std::span<const std::uint8_t>(bytes.data() + offset, n), *this);
    offset += n;
    if (offset >= bytes.size())
      framer.finish(*this);
  }
};

SsrFeed::~SsrFeed() = default;

Result<std::unique_ptr<SsrFeed>> SsrFeed::open(const std::vector<std::string>& paths) {
  std::unique_ptr<SsrFeed> feed(new SsrFeed());
  for (const std::string& path : paths) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
      return make_error(Errc::kNotFound, "{}: cannot open the SSR file", path);
    auto source = std::make_unique<Source>();
    source->path = path;
    source->bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad())
      return make_error(Errc::kIo, "{}: read failed", path);
    feed->sources_.push_back(std::move(source));
  }
  return feed;
}

void SsrFeed::advance(GpsTime t, gnss::SsrStates& ssr) {
  for (auto& s : sources_) {
    if (!s->decoder)
      s->decoder = std::make_unique<rtcm3::Decoder>(rtcm3::DecoderConfig{t, s->path});
    for (;;) {
      if (s->has_pending) {
        if (s->pending->header.epoch > t)
          break;
        ssr.add(*s->pending);
        s->has_pending = false;
        ++s->counts.messages;
      }
      if (s->offset >= s->bytes.size())
        break;
      s->step();
    }
  }
}

SsrFeedCounts SsrFeed::counts() const {
  SsrFeedCounts c;
  for (const auto& s : sources_) {
    c.messages += s->counts.messages;
    c.decode_errors += s->counts.decode_errors;
    if (c.first_error.empty())
      c.first_error = s->counts.first_error;
    c.dropped_bytes += s->framer.stats().dropped_bytes();
  }
  return c;
}

}  // namespace gici::pos
