#include "gici/ubx/messages.hpp"

namespace gici::ubx {

std::optional<SatId> satellite(std::uint8_t gnss_id, std::uint8_t sv_id) noexcept {
  GnssSystem system = GnssSystem::kGps;
  int prn = sv_id;
  switch (static_cast<UbxGnss>(gnss_id)) {
    case UbxGnss::kGps:
      system = GnssSystem::kGps;
      break;
    case UbxGnss::kSbas:
      system = GnssSystem::kSbas;
      break;
    case UbxGnss::kGalileo:
      system = GnssSystem::kGalileo;
      break;
    case UbxGnss::kBeidou:
      system = GnssSystem::kBeidou;
      break;
    case UbxGnss::kQzss:
      system = GnssSystem::kQzss;
      prn = sv_id + 192;
      break;
    case UbxGnss::kGlonass:
      system = GnssSystem::kGlonass;
      break;
    case UbxGnss::kNavic:
      system = GnssSystem::kNavic;
      break;
    default:
      return std::nullopt;
  }
  const SatId sat{system, static_cast<std::uint8_t>(prn > 255 ? 0 : prn)};
  if (!is_valid(sat)) {
    return std::nullopt;
  }
  return sat;
}

std::optional<SignalCode> rinex_signal(std::uint8_t gnss_id, std::uint8_t sig_id) noexcept {
  auto code = [](int band, char attribute) {
    return std::optional<SignalCode>(SignalCode{static_cast<std::uint8_t>(band), attribute});
  };
  switch (static_cast<UbxGnss>(gnss_id)) {
    case UbxGnss::kGps:
      switch (sig_id) {
        case 0:
          return code(1, 'C');
        case 3:
          return code(2, 'L');
        case 4:
          return code(2, 'S');
        case 6:
          return code(5, 'I');
        case 7:
          return code(5, 'Q');
        default:
          return std::nullopt;
      }
    case UbxGnss::kSbas:
      return sig_id == 0 ? code(1, 'C') : std::nullopt;
    case UbxGnss::kGalileo:
      switch (sig_id) {
        case 0:
          return code(1, 'C');
        case 1:
          return code(1, 'B');
        case 3:
          return code(5, 'I');
        case 4:
          return code(5, 'Q');
        case 5:
          return code(7, 'I');
        case 6:
          return code(7, 'Q');
        case 8:
          return code(6, 'B');
        case 9:
          return code(6, 'C');
        case 10:
          return code(6, 'A');
        default:
          return std::nullopt;
      }
    case UbxGnss::kBeidou:
      switch (sig_id) {
        case 0:
        case 1:
          return code(2, 'I');
        case 2:
        case 3:
          return code(7, 'I');
        case 4:
        case 10:
          return code(6, 'I');
        case 5:
          return code(1, 'P');
        case 6:
          return code(1, 'D');
        case 7:
          return code(5, 'P');
        case 8:
          return code(5, 'D');
        default:
          return std::nullopt;
      }
    case UbxGnss::kQzss:
      switch (sig_id) {
        case 0:
          return code(1, 'C');
        case 1:
          return code(1, 'Z');
        case 4:
          return code(2, 'S');
        case 5:
          return code(2, 'L');
        case 8:
          return code(5, 'I');
        case 9:
          return code(5, 'Q');
        default:
          return std::nullopt;
      }
    case UbxGnss::kGlonass:
      switch (sig_id) {
        case 0:
          return code(1, 'C');
        case 2:
          return code(2, 'C');
        default:
          return std::nullopt;
      }
    case UbxGnss::kNavic:
      return sig_id == 0 ? code(5, 'A') : std::nullopt;
    default:
      return std::nullopt;
  }
}

}  // namespace gici::ubx
