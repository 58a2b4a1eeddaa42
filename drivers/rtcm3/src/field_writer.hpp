// The field writer of the RTCM 3 encoders (internal to drivers/rtcm3): scaled
// values rounded to their field's resolution and range-checked; the first
// field that does not fit is named in the error, never written wrapped.
#pragma once

#include <cmath>
#include <cstdint>

#include "gici/core/constants.hpp"
#include "gici/core/result.hpp"
#include "gici/rtcm3/bits.hpp"
#include "gici/rtcm3/encode.hpp"

namespace gici::rtcm3::detail {

// Writes fields with scaling and range checks; the first field that does not
// fit is remembered for the error message.
class FieldWriter {
 public:
  FieldWriter(EncodedMessage& out, std::uint16_t number)
      : out_(out), w_(out.bytes), number_(number) {
    out.bytes.fill(0);
    w_.u(12, number);
  }
  [[nodiscard]] bool failed() const noexcept { return failed_ != nullptr; }
  void u(unsigned bits, std::uint64_t value, const char* name) {
    if (bits < 64 && value >= (std::uint64_t{1} << bits)) {
      fail(name);
    }
    w_.u(bits, value);
  }
  // value / 2^exponent (times 1/pi for semicircle fields), rounded.
  void s(unsigned bits, double value, int exponent, const char* name, bool semicircles = false) {
    const double scaled = std::round(std::ldexp(semicircles ? value / kPi : value, -exponent));
    const double limit = std::ldexp(1.0, static_cast<int>(bits) - 1);
    if (!(scaled >= -limit && scaled < limit)) {
      fail(name);
      w_.s(bits, 0);
      return;
    }
    w_.s(bits, static_cast<std::int64_t>(scaled));
  }
  void us(unsigned bits, double value, int exponent, const char* name, bool semicircles = false) {
    const double scaled = std::round(std::ldexp(semicircles ? value / kPi : value, -exponent));
    if (!(scaled >= 0.0 && scaled < std::ldexp(1.0, static_cast<int>(bits)))) {
      fail(name);
      w_.u(bits, 0);
      return;
    }
    w_.u(bits, static_cast<std::uint64_t>(scaled));
  }
  // Sign-magnitude.
  void sm(unsigned bits, double value, int exponent, const char* name) {
    const double scaled = std::round(std::ldexp(value, -exponent));
    if (!(std::abs(scaled) < std::ldexp(1.0, static_cast<int>(bits) - 1))) {
      fail(name);
      w_.sm(bits, 0);
      return;
    }
    w_.sm(bits, static_cast<std::int64_t>(scaled));
  }
  void raw_s(unsigned bits, std::int64_t value, const char* name) {
    const std::int64_t limit = std::int64_t{1} << (bits - 1);
    if (value < -limit || value >= limit) {
      fail(name);
      value = 0;
    }
    w_.s(bits, value);
  }
  Status finish() {
    if (failed_ != nullptr) {
      return make_error(Errc::kOutOfRange, "rtcm3: message {}: {} does not fit its data field",
                        number_, failed_);
    }
    if (w_.overflow()) {
      return make_error(Errc::kInternal, "rtcm3: message {}: payload overflow", number_);
    }
    out_.size = w_.bytes_used();
    return {};
  }

 private:
  void fail(const char* name) {
    if (failed_ == nullptr) {
      failed_ = name;
    }
  }
  EncodedMessage& out_;
  BitWriter w_;
  std::uint16_t number_;
  const char* failed_ = nullptr;
};

}  // namespace gici::rtcm3::detail
