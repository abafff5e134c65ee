#include "ilme/sensors/mounting.hpp"

#include <cmath>
#include <sstream>

#include "ilme/model/csv.hpp"
#include "ilme/model/status.hpp"

namespace ilme::sensors {

namespace {
constexpr double kHalfPi = 1.57079632679489661923;
}

Mounting defaultMounting() { return Mounting{}; }

std::vector<std::string> mountingNames() {
  return {"portrait", "landscape-left", "landscape-right", "selfie"};
}

Mounting mountingFromString(std::string_view text) {
  const glm::dvec3 z(0, 0, 1), y(0, 1, 0);
  if (text == "portrait") return Mounting{"portrait", glm::dquat(1, 0, 0, 0)};
  if (text == "landscape-left") return Mounting{"landscape-left", glm::angleAxis(-kHalfPi, z)};
  if (text == "landscape-right") return Mounting{"landscape-right", glm::angleAxis(kHalfPi, z)};
  if (text == "selfie") return Mounting{"selfie", glm::angleAxis(2.0 * kHalfPi, y)};
  const std::vector<std::string> parts = splitCsvLine(text);
  if (parts.size() == 4) {
    double v[4];
    bool ok = true;
    for (int i = 0; i < 4 && ok; ++i) {
      try {
        std::size_t used = 0;
        v[i] = std::stod(parts[i], &used);
        ok = used == parts[i].size() && std::isfinite(v[i]);
      } catch (const std::exception&) {
        ok = false;
      }
    }
    const double norm = ok ? std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]) : 0;
    if (ok && norm > 1e-9) {
      return Mounting{"custom", glm::dquat(v[0] / norm, v[1] / norm, v[2] / norm, v[3] / norm)};
    }
  }
  std::ostringstream names;
  for (const auto& n : mountingNames()) names << n << ", ";
  throw InputError("mounting '" + std::string(text) + "' is not one of " + names.str() +
                   "or a quaternion head_from_phone 'qw,qx,qy,qz'");
}

}  // namespace ilme::sensors
