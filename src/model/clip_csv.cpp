#include "ilme/model/clip_csv.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"
#include "ilme/model/status.hpp"

namespace ilme {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTracksHeader = {"frame", "time_ms", "marker", "x",
                                                "y",     "area",    "state"};

}  // namespace

std::vector<std::string> trackMarkers(const ChannelLayout& layout) {
  if (layout.size() % 3 != 0) {
    throw std::invalid_argument("tracks layout: channel count is not a multiple of 3");
  }
  std::vector<std::string> markers;
  for (std::size_t i = 0; i < layout.size(); i += 3) {
    const std::string& x = layout.name(i);
    if (x.size() < 3 || x.compare(x.size() - 2, 2, ".x") != 0) {
      throw std::invalid_argument("tracks layout: channel '" + x + "' should be MARKER.x");
    }
    const std::string marker = x.substr(0, x.size() - 2);
    if (layout.name(i + 1) != marker + ".y" || layout.name(i + 2) != marker + ".area") {
      throw std::invalid_argument("tracks layout: expected " + marker + ".y and " + marker +
                                  ".area after " + x);
    }
    markers.push_back(marker);
  }
  return markers;
}

ChannelLayout tracksLayout(const std::vector<std::string>& markers) {
  std::vector<std::string> names;
  names.reserve(markers.size() * 3);
  for (const auto& m : markers) {
    names.push_back(m + ".x");
    names.push_back(m + ".y");
    names.push_back(m + ".area");
  }
  return ChannelLayout(std::move(names));
}

void writeTracksCsv(const Clip& tracks, const fs::path& path) {
  const std::vector<std::string> markers = trackMarkers(tracks.channels());
  // The `confidence` column (last, so readers that find columns by name, or take the first
  // seven, read the file as before) when the clip carries one.
  bool with_confidence = false;
  for (const Frame& frame : tracks.frames())
    with_confidence = with_confidence || !frame.confidence.empty();
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "frame,time_ms,marker,x,y,area,state" << (with_confidence ? ",confidence\n" : "\n");
    for (std::size_t f = 0; f < tracks.size(); ++f) {
      const Frame& frame = tracks[f];
      for (std::size_t m = 0; m < markers.size(); ++m) {
        const std::size_t c = m * 3;
        out << f << ',' << frame.time_ms << ',' << markers[m] << ','
            << formatNumber(frame.values[c]) << ',' << formatNumber(frame.values[c + 1]) << ','
            << formatNumber(frame.values[c + 2]) << ',' << toString(frame.states[c]);
        if (with_confidence) {
          out << ',';
          if (m < frame.confidence.size()) out << formatNumber(frame.confidence[m]);
        }
        out << '\n';
      }
    }
  });
}

namespace {

Clip readTracksFrom(CsvReader& csv) {
  const fs::path& path = csv.path();
  // Columns by name: the seven of the format, in any order, and optionally `confidence`; other
  // columns (a later version's) are ignored.
  std::array<std::size_t, 7> col{};
  std::optional<std::size_t> confidence_col;
  {
    const auto& header = csv.header();
    for (std::size_t k = 0; k < kTracksHeader.size(); ++k) {
      const auto it = std::find(header.begin(), header.end(), kTracksHeader[k]);
      if (it == header.end()) csv.requireHeader(kTracksHeader);  // refuses, naming the header
      col[k] = static_cast<std::size_t>(it - header.begin());
    }
    const auto it = std::find(header.begin(), header.end(), "confidence");
    if (it != header.end()) confidence_col = static_cast<std::size_t>(it - header.begin());
  }

  // One frame's rows at a time, so a tracks file of an hour (millions of rows) costs the clip and
  // not a copy of every row as well. The first frame names the markers, in the order it lists
  // them; every later frame lists each of them once, in any order.
  struct Row {
    std::int64_t frame, time_ms;
    std::string marker;
    double x, y, area;
    ValueState state;
    float confidence;
    bool has_confidence;
  };
  std::vector<Row> rows;  // the rows of the frame being read
  std::vector<std::string> markers;
  std::unordered_map<std::string, std::size_t> marker_index;
  Clip clip;
  auto addFrame = [&] {
    const Row& first = rows.front();
    const auto expected_frame = static_cast<std::int64_t>(clip.size());
    if (first.frame != expected_frame) {
      throw InputError(path.string() + ": frame " + std::to_string(first.frame) +
                       " found where frame " + std::to_string(expected_frame) +
                       " was expected; frames must be numbered 0, 1, 2, ... with one row per "
                       "marker each");
    }
    if (markers.empty()) {
      for (const Row& row : rows) {
        if (!marker_index.emplace(row.marker, markers.size()).second) {
          throw InputError(path.string() + ": frame " + std::to_string(first.frame) +
                           " lists marker '" + row.marker + "' twice");
        }
        markers.push_back(row.marker);
      }
      clip = Clip(tracksLayout(markers));
    }
    const std::size_t per_frame = markers.size();
    if (rows.size() != per_frame) {
      throw InputError(path.string() + ": frame " + std::to_string(first.frame) + " has " +
                       std::to_string(rows.size()) + " rows for " + std::to_string(per_frame) +
                       " markers; every frame needs one row per marker");
    }
    Frame frame(first.time_ms, per_frame * 3);
    std::vector<bool> seen(per_frame, false);
    bool any_confidence = false;
    std::vector<float> confidence(per_frame, 0.0f);
    for (const Row& row : rows) {
      if (row.time_ms != first.time_ms) {
        throw InputError(path.string() + ": frame " + std::to_string(first.frame) +
                         " has rows with different frame numbers or times");
      }
      const auto found = marker_index.find(row.marker);
      if (found == marker_index.end()) {
        throw InputError(path.string() + ": frame " + std::to_string(first.frame) +
                         " lists marker '" + row.marker +
                         "' that frame 0 lacks; every frame needs one row per marker");
      }
      const std::size_t m = found->second;
      if (seen[m]) {
        throw InputError(path.string() + ": frame " + std::to_string(first.frame) +
                         " lists marker '" + row.marker + "' twice");
      }
      seen[m] = true;
      frame.set(m * 3, row.x, row.state);
      frame.set(m * 3 + 1, row.y, row.state);
      frame.set(m * 3 + 2, row.area, row.state);
      if (row.has_confidence) {
        confidence[m] = row.confidence;
        any_confidence = true;
      }
    }
    if (any_confidence) frame.confidence = std::move(confidence);
    if (!clip.empty() && frame.time_ms <= clip.endMs()) {
      throw InputError(path.string() + ": frame " + std::to_string(first.frame) + " at " +
                       std::to_string(frame.time_ms) +
                       " ms does not come after the previous "
                       "frame's " +
                       std::to_string(clip.endMs()) + " ms");
    }
    clip.append(std::move(frame));
    rows.clear();
  };
  while (csv.next()) {
    Row row{csv.integer(col[0]),
            csv.integer(col[1]),
            std::string(csv.field(col[2])),
            csv.number(col[3]),
            csv.number(col[4]),
            csv.number(col[5]),
            ValueState::observed,
            0.0f,
            false};
    const auto state = valueStateFromString(csv.field(col[6]));
    if (!state || *state == ValueState::missing) {
      csv.fail("state '" + std::string(csv.field(col[6])) +
               "' is not one of found, interpolated, lost, hidden");
    }
    if (confidence_col && !csv.isEmpty(*confidence_col)) {
      const double c = csv.number(*confidence_col);
      if (c < 0.0 || c > 1.0) csv.fail("confidence " + std::to_string(c) + " is not in 0..1");
      row.confidence = static_cast<float>(c);
      row.has_confidence = true;
    }
    row.state = *state;
    if (row.marker.empty()) csv.fail("the marker name is empty");
    if (!rows.empty() && row.frame != rows.front().frame) addFrame();
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(path.string() + ": no rows after the header");
  addFrame();
  return clip;
}

}  // namespace

Clip readTracksCsv(const fs::path& path) {
  CsvReader csv(path);
  return readTracksFrom(csv);
}

Clip parseTracksCsv(const std::string& text, const std::string& name) {
  CsvReader csv(name, text);
  return readTracksFrom(csv);
}

void writeWideCsv(const Clip& clip, const fs::path& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "time_ms";
    for (const auto& name : clip.channels().names()) out << ',' << name;
    out << '\n';
    for (const Frame& frame : clip.frames()) {
      out << frame.time_ms;
      for (std::size_t c = 0; c < frame.size(); ++c) {
        out << ',';
        if (frame.isReal(c)) out << formatNumber(frame.values[c]);
      }
      out << '\n';
    }
  });
}

namespace {

Clip readWideFrom(CsvReader& csv) {
  const fs::path& path = csv.path();
  const auto& header = csv.header();
  if (header.empty() || header[0] != "time_ms") {
    throw InputError(path.string() + ": the first column must be 'time_ms'");
  }
  std::vector<std::string> names(header.begin() + 1, header.end());
  Clip clip;
  try {
    clip = Clip(ChannelLayout(names));
  } catch (const std::invalid_argument& e) {
    throw InputError(path.string() + ": " + e.what());
  }
  while (csv.next()) {
    Frame frame(csv.integer(0), names.size());
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (!csv.isEmpty(c + 1)) frame.set(c, csv.number(c + 1));
    }
    if (!clip.empty() && frame.time_ms <= clip.endMs()) {
      csv.fail("time " + std::to_string(frame.time_ms) + " ms does not come after " +
               std::to_string(clip.endMs()) + " ms");
    }
    clip.append(std::move(frame));
  }
  return clip;
}

}  // namespace

Clip readWideCsv(const fs::path& path) {
  CsvReader csv(path);
  return readWideFrom(csv);
}

Clip parseWideCsv(const std::string& text, const std::string& name) {
  CsvReader csv(name, text);
  return readWideFrom(csv);
}

}  // namespace ilme
