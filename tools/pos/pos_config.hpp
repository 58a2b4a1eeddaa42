// gici-pos settings as the command line and the YAML file (-c CONFIG.yaml)
// give them: one key per long option, same name, same values. The file is
// read first; options given on the command line override it.
//
//   mode: rtd                 # --mode spp | rtd | rtk | ppp
//   static: false             # --static (rtk, ppp: the rover does not move)
//   rcv-antex: rcv.atx        # --rcv-antex (rtk: receiver antenna offsets)
//   systems: GEJ              # --systems
//   elevation-mask: 15        # --elevation-mask (deg)
//   frequencies: L1           # --frequencies L1 | L1L2 | L1L2L5 (or 1 | 2 | 3)
//   smoothing: 300            # --smoothing (s)
//   exclude: G01,E12          # --exclude
//   exclude-file: prns.txt    # --exclude-file (satellites separated by blanks or commas)
//   coordinates: llh          # --coordinates llh | xyz
//   time-format: calendar     # --time-format calendar | week
//   base-position: X,Y,Z      # --base-position (m)
//   max-base-age: 30          # --max-base-age (s)
//   sp3: a.SP3.gz,b.SP3.gz    # --sp3 (a list: comma-separated paths)
//   clk: c.CLK.gz             # --clk
//   antex: igs14.atx          # --antex
//   missing-sat-antenna: reject  # --missing-sat-antenna reject | com
//   no-solid-tide: false      # --no-solid-tide (ppp, ppp-tc: data without the tides)
//   no-windup: false          # --no-windup (ppp, ppp-tc: data without the phase wind-up)
//   ppp-ar: false             # --ppp-ar (ppp, ppp-tc: phase without satellite phase biases)
//   output: out.pos           # -o / --output
//   output-format: pos        # --output-format pos | nmea | tum
//   quiet: false              # -q / --quiet
//   inputs: rover.obs,nav.rnx # the positional inputs (command-line inputs replace them)
//
// Unknown keys, wrong types and values out of range are errors naming the
// file, the line and the key (core/config_yaml.hpp).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "gici/core/config.hpp"
#include "gici/core/result.hpp"
#include "pos_pipeline.hpp"

namespace gici::pos {

struct PosArgs {
  std::string mode = "spp";
  bool static_rover = false;
  std::string rcv_antex;
  std::string systems = "GREC";
  double elevation_mask_deg = 15.0;
  std::string frequencies = "L1";
  double smoothing_s = 300.0;
  std::string exclude;
  std::string exclude_file;
  std::string coordinates = "llh";
  std::string time_format = "calendar";
  std::string base_position;
  double max_base_age_s = 30.0;
  std::string sp3;
  std::string clk;
  std::string antex;
  std::string missing_sat_antenna = "reject";
  bool no_solid_tide = false;
  bool no_windup = false;
  bool ppp_ar = false;
  std::string output;
  std::string output_format = "pos";
  bool quiet = false;
  std::string inputs;
};

void describe(config::Visitor& v, PosArgs& args);

// Comma-separated list; empty items are dropped.
std::vector<std::string> split_list(const std::string& text);

// Satellites ("G01 G03,E12", separated by blanks, tabs, new lines or commas);
// an item that is not a satellite is an error naming `source` and the item.
Result<std::vector<SatId>> parse_satellite_list(std::string_view text, std::string_view source);
// The same from a file (at most 1 MB; kIo when it cannot be read).
Result<std::vector<SatId>> read_satellite_list_file(const std::string& path);

// The run's options from the settings (kInvalidArgument naming the option).
Result<PosOptions> to_options(const PosArgs& args);

}  // namespace gici::pos
