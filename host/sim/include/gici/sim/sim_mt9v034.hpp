// Register-level model of the Onsemi MT9V034 image sensor behind a SimI2c,
// and the frames its registers imply, fed into a SimCamera.
//
// What is modelled (facts from the MT9V034 data sheet; the register table is
// repeated in drivers/mt9v034/include/gici/mt9v034/registers.hpp):
//  - 16-bit registers behind 8-bit addresses, big-endian on the bus: a write
//    [addr, MSB, LSB, MSB, LSB, ...] stores addr, addr + 1, ...; a read after
//    [addr] returns MSB, LSB of addr, then of addr + 1, ...;
//  - CHIP_VERSION 0x1324 (read-only: writes are ignored), the reset values of
//    the window, blanking, chip control, shutter, gain and AEC/AGC registers,
//    each stored under the mask of its implemented bits; registers the model
//    does not know read 0 and ignore writes;
//  - RESET bit 0: while it is 1 the digital logic is held in reset (every
//    register back to its default, other writes ignored); writing 0 releases
//    it and restarts the frame grid;
//  - frame timing from the registers and the pixel clock (the "Frame Time"
//    table): frame_px = height * row_px + max(vblank * row_px + 4,
//    (coarse + 2 - height) * row_px + fine + 4), row_px = width + hblank;
//    exposure = coarse * row_px + fine; global shutter, simultaneous mode: the
//    exposure of a frame ends when its readout (height * row_px) starts;
//  - master mode (CHIP_CONTROL[4:3] = 1): frames one frame period apart, the
//    first one a frame period after the reset was released; a write to a
//    timing register restarts the grid the same way (a frame in progress is
//    abandoned); snapshot mode (3): one frame per trigger() pulse, exposure
//    from the pulse, then readout;
//  - the image: a deterministic test pattern (a checkerboard of 32-pixel
//    squares moving by a seed-dependent step per frame, brightness scaled by
//    the analog gain and the exposure), its first 8 pixels of row 0 carrying
//    the frame counter (little endian) so a consumer can check order; or,
//    with a scene (SimMt9v034Config::scene), the scene's image of the
//    frame's exposure mid (board time), its first 8 pixels the counter too
//    (the scene's levels are its own: gain and exposure do not scale them).
// Left out: context B, binning, HDR, AEC/AGC behaviour (the enable bits are
// stored only), LVDS, black level, the row noise correction, the test
// pattern register, 8-bit (byte-wise) register access.
//
// Faults to inject: no acknowledge (the next transfers fail with Errc::kIo, or
// all while not answering), a wrong chip version, bit flips on reads (xor mask
// on the answer of one register or of any), a register upset (poke).
//
// Thread-safe (one lock); no allocation per transfer or per frame fed (the
// image buffer is sized when the window changes).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <vector>

#include "gici/hal/camera.hpp"
#include "gici/sim/sim_camera.hpp"
#include "gici/sim/sim_clock.hpp"
#include "gici/sim/sim_i2c.hpp"

namespace gici::sim {

// What the sensor looks at: the image of the frame whose exposure is centred
// on exposure_mid_ns (board time). Implemented outside host/sim (a scene
// renderer); called from feed() with the model's lock held, so it must not
// call back into the model, and should not allocate.
class SceneImageSource {
 public:
  virtual ~SceneImageSource() = default;
  // Fills width x height GREY pixels (rows stride_bytes apart) of `image`.
  virtual void render(std::int64_t exposure_mid_ns, std::span<std::uint8_t> image,
                      std::uint32_t width, std::uint32_t height,
                      std::uint32_t stride_bytes) noexcept = 0;
};

struct SimMt9v034Config {
  std::uint8_t address = 0x48;  // 7-bit (S_CTRL_ADR1/0 low: 0x90 / 0x91 as 8-bit)
  double pixel_clock_hz = 26.6e6;
  std::uint64_t pattern_seed = 1;
  // Which instant the capture stamps (and when the frame is pushed into the camera).
  hal::FrameTimestamp timestamp_kind = hal::FrameTimestamp::kEndOfFrame;
  std::shared_ptr<SceneImageSource> scene;  // null: the test pattern
};

// The timing the model's registers imply now (pixel clocks and ns).
struct SimFrameTiming {
  std::int64_t row_px = 0;
  std::int64_t frame_px = 0;
  std::int64_t exposure_px = 0;
  std::int64_t readout_px = 0;
  std::int64_t frame_period_ns = 0;
  std::int64_t exposure_ns = 0;
  std::int64_t readout_ns = 0;
};

// One frame the model produced.
struct SimFrameRecord {
  std::uint64_t index = 0;  // frames produced since construction
  std::int64_t exposure_start_ns = 0;
  std::int64_t exposure_end_ns = 0;  // = readout start
  std::int64_t readout_end_ns = 0;
  std::int64_t stamp_ns = 0;  // what the capture reports (timestamp_kind)
  [[nodiscard]] std::int64_t exposure_mid_ns() const noexcept {
    return exposure_start_ns + (exposure_end_ns - exposure_start_ns) / 2;
  }
};

class SimMt9v034 final : public I2cRegisterModel {
 public:
  static constexpr std::uint16_t kChipVersion = 0x1324;

  SimMt9v034(SimClock& clock, const SimMt9v034Config& config = {});

  Status on_transfer(std::uint8_t address, std::span<const std::uint8_t> tx,
                     std::span<std::uint8_t> rx) override;

  // Frames: pushes into `camera` every frame whose capture stamp is at or
  // before until_ns and that was not pushed yet, oldest first; returns how
  // many. The camera's window must match the sensor's (else the push error).
  // `last` (if not null) receives the newest frame pushed.
  Result<std::size_t> feed(SimCamera& camera, std::int64_t until_ns,
                           SimFrameRecord* last = nullptr);
  // Snapshot mode: a pulse on the EXPOSURE input at t_ns (ignored in master
  // mode; up to 16 pending pulses, further ones are counted and lost).
  void trigger(std::int64_t t_ns);
  // The capture stamp of the next frame feed() would push (kWaitForever when
  // none is scheduled: snapshot mode without a pending pulse).
  [[nodiscard]] std::int64_t next_stamp_ns();

  [[nodiscard]] SimFrameTiming timing();
  [[nodiscard]] std::uint64_t frames_produced();
  [[nodiscard]] std::uint64_t lost_triggers();

  // Fault injection.
  // The `count` transfers after the next `after` ones: no acknowledge.
  void fail_transfers(std::uint32_t count, std::uint32_t after = 0);
  void set_answering(bool answering);  // false: every transfer fails
  void set_chip_version(std::uint16_t value);
  void restore_chip_version();
  // The next `count` reads of register `reg` (any register when reg < 0)
  // answer value ^ xor_mask.
  void corrupt_reads(int reg, std::uint16_t xor_mask, std::uint32_t count);
  void poke(std::uint8_t reg, std::uint16_t value);  // upset, no side effects

  // Introspection.
  [[nodiscard]] std::uint16_t peek(std::uint8_t reg);
  [[nodiscard]] std::uint64_t soft_resets();
  [[nodiscard]] std::uint64_t register_writes();

 private:
  struct RegInfo {
    std::uint16_t reset_value = 0;
    std::uint16_t mask = 0;  // implemented bits
    bool known = false;
    bool writable = false;
    bool timing = false;  // a write restarts the frame grid
  };
  void reset_registers_locked();
  void restart_grid_locked(std::int64_t now_ns);
  void write_locked(std::uint8_t reg, std::uint16_t value, std::int64_t now_ns);
  [[nodiscard]] std::uint16_t read_locked(std::uint8_t reg);
  [[nodiscard]] SimFrameTiming timing_locked() const;
  [[nodiscard]] bool snapshot_locked() const;
  // The next frame (not yet pushed) or false when none is scheduled.
  bool next_frame_locked(SimFrameRecord& out) const;
  void render_locked(const SimFrameRecord& frame, const SimFrameTiming& timing);
  [[nodiscard]] std::int64_t ns_of(std::int64_t px) const noexcept;

  SimClock& clock_;
  const SimMt9v034Config config_;
  std::mutex mutex_;
  std::array<RegInfo, 256> info_{};
  std::array<std::uint16_t, 256> regs_{};
  std::uint8_t pointer_ = 0;
  // Master-mode grid: readout of the next frame starts at grid_ns_ + ns(grid_px_).
  std::int64_t grid_ns_ = 0;
  std::int64_t grid_px_ = 0;
  std::uint64_t frames_ = 0;
  std::array<std::int64_t, 16> triggers_{};
  std::size_t trigger_head_ = 0;
  std::size_t trigger_count_ = 0;
  std::uint64_t lost_triggers_ = 0;
  std::vector<std::uint8_t> image_;
  // Faults.
  std::uint32_t fail_count_ = 0;
  std::uint32_t fail_after_ = 0;
  bool answering_ = true;
  bool chip_version_override_ = false;
  std::uint16_t chip_version_ = kChipVersion;
  int corrupt_reg_ = -1;
  std::uint16_t corrupt_mask_ = 0;
  std::uint32_t corrupt_count_ = 0;
  std::uint64_t soft_resets_ = 0;
  std::uint64_t writes_ = 0;
};

}  // namespace gici::sim
