// SSR correction files (RTCM 3, as an SSR stream was recorded or as gici-ssr
// writes them) fed to gnss::SsrStates in time order: before each observation
// epoch, every message whose epoch is not later than the epoch's time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/ssr.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ssr_states.hpp"

namespace gici::pos {

struct SsrFeedCounts {
  std::uint64_t messages = 0;       // SSR messages added
  std::uint64_t decode_errors = 0;  // frames the decoder refused
  std::string first_error;          // the first of them (names the file)
  std::uint64_t dropped_bytes = 0;  // framing: bytes outside valid frames
};

class SsrFeed {
 public:
  // Reads the files whole (kIo / kNotFound naming the file).
  static Result<std::unique_ptr<SsrFeed>> open(const std::vector<std::string>& paths);
  ~SsrFeed();
  // Adds every message of an epoch <= t (in each file's order) to `ssr`.
  void advance(GpsTime t, gnss::SsrStates& ssr);
  [[nodiscard]] SsrFeedCounts counts() const;

 private:
  struct Source;
  SsrFeed() = default;
  std::vector<std::unique_ptr<Source>> sources_;
};

}  // namespace gici::pos
