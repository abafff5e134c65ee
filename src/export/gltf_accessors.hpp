// Steps both glTF writers share (gltf.cpp writes Ilme's own .glb, character_export.cpp appends
// to the animator's): an accessor's per-component min and max, and rotation keys kept in one
// hemisphere so LINEAR interpolation takes the short way.
#pragma once

#include <QJsonArray>
#include <QJsonObject>
#include <algorithm>
#include <cstddef>
#include <glm/gtc/quaternion.hpp>
#include <limits>
#include <vector>

namespace ilme::exporter {

// Sets the accessor's "min" and "max" from `data`, `components` floats per element.
inline void setAccessorBounds(QJsonObject& accessor, const std::vector<float>& data,
                              int components) {
  QJsonArray lo, hi;
  const auto step = static_cast<std::size_t>(components);
  for (std::size_t c = 0; c < step; ++c) {
    float mn = std::numeric_limits<float>::max(), mx = std::numeric_limits<float>::lowest();
    for (std::size_t i = c; i < data.size(); i += step) {
      mn = std::min(mn, data[i]);
      mx = std::max(mx, data[i]);
    }
    lo.append(static_cast<double>(mn));
    hi.append(static_cast<double>(mx));
  }
  accessor["min"] = lo;
  accessor["max"] = hi;
}

// Appends `q` as x, y, z, w, negated when that keeps it in the hemisphere of the key before
// (`previous`, which it then becomes).
inline void appendContinuousRotation(std::vector<float>& values, glm::dquat q, glm::dquat& previous,
                                     bool first) {
  if (!first && glm::dot(q, previous) < 0.0) q = -q;
  previous = q;
  values.insert(values.end(), {static_cast<float>(q.x), static_cast<float>(q.y),
                               static_cast<float>(q.z), static_cast<float>(q.w)});
}

}  // namespace ilme::exporter
