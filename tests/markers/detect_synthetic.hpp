// Synthetic luma frames with known marker centres for the detection tests: soft Gaussian blobs on
// a dark, noisy, unevenly lit background, plus optional glints (tiny bright specks).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace ilme::test {

struct Blob {
  double x = 0.0;  // centre; pixel centres at integer + 0.5 (docs/formats.md)
  double y = 0.0;
  double sigma_x = 3.0;
  double sigma_y = 3.0;
  double peak = 200.0;  // added to the background at the centre
};

struct SyntheticFrame {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> luma;
  std::vector<Blob> markers;
};

inline void addBlob(std::vector<double>& image, int width, int height, const Blob& b) {
  const int reach_x = static_cast<int>(std::ceil(4 * b.sigma_x)) + 1;
  const int reach_y = static_cast<int>(std::ceil(4 * b.sigma_y)) + 1;
  for (int y = std::max(0, int(b.y) - reach_y); y <= std::min(height - 1, int(b.y) + reach_y);
       ++y) {
    for (int x = std::max(0, int(b.x) - reach_x); x <= std::min(width - 1, int(b.x) + reach_x);
         ++x) {
      const double dx = (x + 0.5 - b.x) / b.sigma_x;
      const double dy = (y + 0.5 - b.y) / b.sigma_y;
      image[static_cast<std::size_t>(y) * width + x] +=
          b.peak * std::exp(-0.5 * (dx * dx + dy * dy));
    }
  }
}

// `count` markers at random sub-pixel places at least 40 px apart and from the border, on a
// background of 15..45 (a left-to-right lighting gradient) with Gaussian noise of sigma 3.
inline SyntheticFrame renderMarkers(int width, int height, int count, unsigned seed,
                                    int glints = 0) {
  std::mt19937 random(seed);
  SyntheticFrame frame;
  frame.width = width;
  frame.height = height;
  const double scale = std::min(width, height) / 720.0;
  std::uniform_real_distribution<double> px(40.0, width - 40.0);
  std::uniform_real_distribution<double> py(40.0, height - 40.0);
  std::uniform_real_distribution<double> sigma(2.2 * scale, 3.5 * scale);
  std::uniform_real_distribution<double> peak(150.0, 210.0);
  auto farFromAll = [&](double x, double y) {
    for (const Blob& b : frame.markers) {
      if (std::hypot(b.x - x, b.y - y) < 40.0) return false;
    }
    return true;
  };
  while (static_cast<int>(frame.markers.size()) < count) {
    Blob b;
    b.x = px(random);
    b.y = py(random);
    if (!farFromAll(b.x, b.y)) continue;
    b.sigma_x = b.sigma_y = sigma(random);
    b.peak = peak(random);
    frame.markers.push_back(b);
  }
  std::vector<double> image(static_cast<std::size_t>(width) * height);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x)
      image[static_cast<std::size_t>(y) * width + x] = 15.0 + 30.0 * x / width;
  }
  for (const Blob& b : frame.markers) addBlob(image, width, height, b);
  for (int g = 0; g < glints;) {
    Blob glint{px(random), py(random), 0.5, 0.5, 200.0};
    if (!farFromAll(glint.x, glint.y)) continue;
    addBlob(image, width, height, glint);
    ++g;
  }
  std::normal_distribution<double> noise(0.0, 3.0);
  frame.luma.resize(image.size());
  for (std::size_t i = 0; i < image.size(); ++i) {
    frame.luma[i] =
        static_cast<std::uint8_t>(std::clamp(std::lround(image[i] + noise(random)), 0L, 255L));
  }
  return frame;
}

}  // namespace ilme::test
