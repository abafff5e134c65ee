#include "ilme/filters/one_euro.hpp"

#include <cmath>
#include <sstream>

namespace ilme::filters {

Status OneEuroOptions::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(min_cutoff_hz)) {
    return Status::invalid("min_cutoff_hz is " + std::to_string(min_cutoff_hz) +
                           "; it must be a positive frequency in Hz (try 0.5)");
  }
  if (!std::isfinite(beta) || beta < 0.0) {
    return Status::invalid("beta is " + std::to_string(beta) + "; it must be 0 or more (try 0.1)");
  }
  if (!positive(d_cutoff_hz)) {
    return Status::invalid("d_cutoff_hz is " + std::to_string(d_cutoff_hz) +
                           "; it must be a positive frequency in Hz (try 3)");
  }
  return Status::ok();
}

OneEuroFilter::OneEuroFilter(OneEuroOptions options) : options_(std::move(options)) {
  throwIfInvalid(options_.validate(), "one euro filter");
}

std::string OneEuroFilter::name() const {
  std::ostringstream out;
  out << "one-euro(" << options_.min_cutoff_hz << " Hz, beta " << options_.beta
      << (options_.zero_phase ? ", zero-phase" : "") << ")";
  return out.str();
}

namespace {

constexpr double kTwoPi = 6.283185307179586;

double alpha(double cutoff_hz, double dt_s) {
  return 1.0 / (1.0 + 1.0 / (kTwoPi * cutoff_hz * dt_s));
}

// One pass over the real samples of a `dim`-value group starting at `channel` (dim 1: a plain
// channel, dim 4: a quaternion), in time order or reversed. Writes each real sample's filtered
// values to out[i * dim ..]; unreal samples are left as they are.
void pass(const std::vector<Frame>& frames, std::size_t channel, int dim, bool forward,
          const OneEuroOptions& options, std::vector<double>& out) {
  const std::size_t n = frames.size();
  bool have_previous = false;
  double previous_time_ms = 0.0;
  double xhat[4] = {0, 0, 0, 0};
  double dxhat[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = forward ? k : n - 1 - k;
    const Frame& frame = frames[i];
    if (!frame.isReal(channel)) continue;
    double x[4];
    for (int d = 0; d < dim; ++d) x[d] = frame.values[channel + d];
    if (dim == 4 && have_previous) {
      // q and -q are the same rotation: follow the previous output's hemisphere.
      double dot = 0;
      for (int d = 0; d < 4; ++d) dot += x[d] * xhat[d];
      if (dot < 0) {
        for (int d = 0; d < 4; ++d) x[d] = -x[d];
      }
    }
    if (!have_previous) {
      for (int d = 0; d < dim; ++d) xhat[d] = x[d], dxhat[d] = 0.0;
      have_previous = true;
    } else {
      const double dt_s = std::abs(static_cast<double>(frame.time_ms) - previous_time_ms) / 1000.0;
      const double a_d = alpha(options.d_cutoff_hz, dt_s);
      double speed_sq = 0.0;
      for (int d = 0; d < dim; ++d) {
        const double dx = (x[d] - xhat[d]) / dt_s;
        dxhat[d] += a_d * (dx - dxhat[d]);
        speed_sq += dxhat[d] * dxhat[d];
      }
      const double cutoff_hz = options.min_cutoff_hz + options.beta * std::sqrt(speed_sq);
      const double a = alpha(cutoff_hz, dt_s);
      for (int d = 0; d < dim; ++d) xhat[d] += a * (x[d] - xhat[d]);
    }
    previous_time_ms = static_cast<double>(frame.time_ms);
    for (int d = 0; d < dim; ++d) out[i * dim + d] = xhat[d];
  }
}

void normalize4(double* q) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (norm > 0) {
    for (int d = 0; d < 4; ++d) q[d] /= norm;
  }
}

}  // namespace

std::vector<Frame> OneEuroFilter::run(const std::vector<Frame>& frames,
                                      const ChannelLayout& layout) const {
  std::vector<bool> selected(layout.size(), options_.channels.empty());
  for (const auto& name : options_.channels) selected[layout.index(name)] = true;
  std::vector<Frame> out = frames;
  const std::size_t n = frames.size();

  auto filterGroup = [&](std::size_t channel, int dim) {
    std::vector<double> forward(n * dim, 0.0), backward;
    pass(frames, channel, dim, true, options_, forward);
    if (options_.zero_phase) {
      backward.assign(n * dim, 0.0);
      pass(frames, channel, dim, false, options_, backward);
    }
    for (std::size_t i = 0; i < n; ++i) {
      if (!frames[i].isReal(channel)) continue;
      double v[4];
      for (int d = 0; d < dim; ++d) v[d] = forward[i * dim + d];
      if (options_.zero_phase) {
        double sign = 1.0;
        if (dim == 4) {
          double dot = 0;
          for (int d = 0; d < 4; ++d) dot += v[d] * backward[i * dim + d];
          sign = dot < 0 ? -1.0 : 1.0;
        }
        for (int d = 0; d < dim; ++d) v[d] = 0.5 * (v[d] + sign * backward[i * dim + d]);
      }
      if (dim == 4) normalize4(v);
      for (int d = 0; d < dim; ++d) out[i].values[channel + d] = v[d];
    }
  };

  for (std::size_t c = 0; c < layout.size(); ++c) {
    if (selected[c] && !layout.isRotationChannel(c)) filterGroup(c, 1);
  }
  for (std::size_t s : layout.rotationStarts()) {
    if (selected[s]) filterGroup(s, 4);
  }
  return out;
}

}  // namespace ilme::filters
