// What the benches read from a synthetic capture's truth (truth/capture.json, docs/formats.md
// "Synthetic capture folder"): the times of its three calibration expressions.
#pragma once

#include <QFile>
#include <QJsonDocument>
#include <QJsonObject>
#include <array>
#include <cstdint>
#include <filesystem>

#include "ilme/model/status.hpp"

namespace ilme::bench {

// Neutral, min and max frame times, ms (CalibrateVideoOptions::times_ms order).
inline std::array<std::int64_t, 3> calibrationTimes(const std::filesystem::path& capture_json) {
  QFile file(QString::fromStdString(capture_json.string()));
  if (!file.open(QIODevice::ReadOnly)) throw InputError(capture_json.string() + ": cannot read");
  const QJsonObject cal =
      QJsonDocument::fromJson(file.readAll()).object()["calibration"].toObject();
  std::array<std::int64_t, 3> t{};
  const char* names[3] = {"neutral", "min", "max"};
  for (int i = 0; i < 3; ++i) {
    t[i] = static_cast<std::int64_t>(cal[names[i]].toObject()["frame_time_ms"].toDouble());
  }
  return t;
}

}  // namespace ilme::bench
