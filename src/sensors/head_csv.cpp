#include "ilme/sensors/head_csv.hpp"

#include <cmath>
#include <stdexcept>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/status.hpp"
#include "ilme/sensors/head.hpp"

namespace ilme::sensors {

namespace {
const std::vector<std::string> kHeader = {"time_ms", "yaw_deg", "pitch_deg", "roll_deg",
                                          "qw",      "qx",      "qy",        "qz"};
}

void writeHeadCsv(const Clip& head, const std::filesystem::path& path) {
  if (!(head.channels() == headLayout())) {
    throw std::invalid_argument("writeHeadCsv: the clip does not have the head layout");
  }
  writeFileAtomically(path, [&](std::ostream& out) {
    for (std::size_t i = 0; i < kHeader.size(); ++i) out << (i ? "," : "") << kHeader[i];
    out << '\n';
    for (const Frame& f : head.frames()) {
      out << f.time_ms;
      for (double v : f.values) out << ',' << formatNumber(v);
      out << '\n';
    }
  });
}

namespace {

Clip readHeadFrom(CsvReader& csv) {
  const std::filesystem::path& path = csv.path();
  csv.requireHeader(kHeader);
  Clip head(headLayout());
  while (csv.next()) {
    Frame f(csv.integer(0), 7);
    for (std::size_t c = 0; c < 7; ++c) f.set(c, csv.number(c + 1));
    const double n = std::sqrt(f.values[3] * f.values[3] + f.values[4] * f.values[4] +
                               f.values[5] * f.values[5] + f.values[6] * f.values[6]);
    if (std::abs(n - 1.0) > 1e-3) {
      csv.fail("the quaternion qw,qx,qy,qz has length " + formatFixed(n, 6) +
               "; it must be a unit quaternion");
    }
    if (!head.empty() && f.time_ms <= head.endMs()) {
      csv.fail("time_ms " + std::to_string(f.time_ms) + " does not come after " +
               std::to_string(head.endMs()) + "; rows must be in increasing time");
    }
    head.append(std::move(f));
  }
  if (head.empty()) throw InputError(path.string() + ": no rows after the header");
  return head;
}

}  // namespace

Clip readHeadCsv(const std::filesystem::path& path) {
  CsvReader csv(path);
  return readHeadFrom(csv);
}

Clip parseHeadCsv(const std::string& text, const std::string& name) {
  CsvReader csv(name, text);
  return readHeadFrom(csv);
}

}  // namespace ilme::sensors
