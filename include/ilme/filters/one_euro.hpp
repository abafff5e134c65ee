// OneEuroFilter: an adaptive low-pass filter for noisy real-time signals (Casiez, Roussel and
// Vogel, "1 Euro Filter: A Simple Speed-based Low-pass Filter for Noisy Input in Interactive
// Systems", CHI 2012). At rest it smooths hard (little jitter); as the signal speeds up its cutoff
// rises (little lag). Per channel, for each sample x_i at time t_i (dt = t_i - t_{i-1} in seconds):
//
//   alpha(fc) = 1 / (1 + 1 / (2 pi fc dt))                 smoothing factor of a cutoff fc (Hz)
//   dx_i      = (x_i - xhat_{i-1}) / dt                     raw speed
//   dxhat_i   = dxhat_{i-1} + alpha(d_cutoff) (dx_i - dxhat_{i-1})
//   fc_i      = min_cutoff + beta |dxhat_i|
//   xhat_i    = xhat_{i-1} + alpha(fc_i) (x_i - xhat_{i-1})
//
// with xhat_0 = x_0 and dxhat_0 = 0. Times come from the frames (variable frame rate is fine).
// Only real values are filtered; a lost or missing value is neither used nor changed, and the next
// real value is filtered over the whole time since the last real one. Rotation groups (NAME.qw..qz)
// are filtered as 4-vectors (signs aligned to the previous output, speed = the 4-vector's norm)
// and renormalized.
//
// The filter is causal (it lags a little in motion). `zero_phase` also runs it backwards in time
// and averages both passes, which cancels the lag of an offline take (the thesis's moving average
// is centred, too). bench/smoothing_bench compares it with MovingAverage(2) against truth.
#pragma once

#include <string>
#include <vector>

#include "ilme/model/clip.hpp"
#include "ilme/model/status.hpp"

namespace ilme::filters {

// Defaults chosen by bench/smoothing_bench (bench/README.md, "Smoothing"): on speech-like marker
// motion in pixels at 30 fps they are as still at rest as the thesis's MovingAverage(2) (0.77 of
// its jitter) with a third of its error in motion, keeping 0.78 of a 5 Hz motion (MA(2): 0.20).
struct OneEuroOptions {
  // Cutoff at rest, Hz; default 0.5. Lower = less jitter at rest but more lag when motion starts.
  double min_cutoff_hz = 0.5;
  // Cutoff increase per unit of speed, Hz per (channel unit / s); default 0.1 (pixels: a marker
  // moving 100 px/s gets +10 Hz). Higher = less lag in fast motion, more jitter in it. Scale it
  // with the channel's units (normalized face units are ~1/50 of a pixel: try 5).
  double beta = 0.1;
  // Cutoff of the speed estimate, Hz; default 3 (the authors suggest 1; 3 reacts faster to a
  // marker starting to move, which speech needs).
  double d_cutoff_hz = 3.0;
  // Also filter backwards and average the two passes (offline takes: no lag); default true. No
  // causal setting matched MovingAverage(2)'s stillness at rest without lag in motion.
  bool zero_phase = true;
  // Channels to filter, by name; empty = every channel.
  std::vector<std::string> channels;

  Status validate() const;
};

class OneEuroFilter : public IFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions options);
  std::vector<Frame> run(const std::vector<Frame>& frames,
                         const ChannelLayout& layout) const override;
  std::string name() const override;

 private:
  OneEuroOptions options_;
};

}  // namespace ilme::filters
