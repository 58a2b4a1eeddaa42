// gins-walk's u-blox capture (RXM-RAWX + SFRBX) decoded with drivers/ubx and
// written as RINEX 3.04 observation and navigation files, for the tests that
// run the gici-pos pipelines on it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/gnss_obs.hpp"
#include "gici/rinex/writer.hpp"
#include "gici/ubx/decoder.hpp"
#include "gici/ubx/framer.hpp"

namespace gici::testing {

struct WalkRinex {
  std::string obs, nav;
  bool ok = false;
};

// Writes the two files into the temporary folder with `stem` and the process
// id in their names; the caller removes them.
inline WalkRinex write_gins_walk_rinex(const std::filesystem::path& ubx, const std::string& stem) {
  class Collect : public ubx::Handler {
   public:
    void on_epoch(const ObsEpoch& e) override { epochs.push_back(std::make_unique<ObsEpoch>(e)); }
    void on_kepler_ephemeris(const KeplerEphemeris& e) override { nav.kepler.push_back(e); }
    std::vector<std::unique_ptr<ObsEpoch>> epochs;
    NavData nav;
  };
  WalkRinex out;
  std::ifstream in(ubx, std::ios::binary);
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  Collect c;
  ubx::Framer framer;
  ubx::Decoder decoder(c);
  framer.feed(bytes, decoder);
  framer.finish(decoder);
  if (c.epochs.empty()) {
    ADD_FAILURE() << ubx << ": no epochs decoded";
    return out;
  }
  const std::string tag = stem + "_" + std::to_string(::getpid());
  out.obs = (std::filesystem::temp_directory_path() / (tag + ".obs")).string();
  out.nav = (std::filesystem::temp_directory_path() / (tag + ".nav")).string();
  rinex::ObsHeader header;
  header.version = 3.04;
  header.system = 'M';
  header.first_obs = c.epochs.front()->time;
  for (const auto& e : c.epochs)
    rinex::add_observed_types(header, *e);
  auto writer = rinex::ObsWriter::create(out.obs, header);
  if (!writer.ok()) {
    ADD_FAILURE() << writer.error().message();
    return out;
  }
  for (const auto& e : c.epochs) {
    if (!(*writer)->write_epoch(*e).ok()) {
      ADD_FAILURE() << out.obs << ": write failed";
      return out;
    }
  }
  if (!(*writer)->close().ok() || !rinex::write_nav_file(out.nav, c.nav).ok()) {
    ADD_FAILURE() << "cannot write " << out.obs << " / " << out.nav;
    return out;
  }
  out.ok = true;
  return out;
}

}  // namespace gici::testing
