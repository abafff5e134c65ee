#include "ilme/pipeline/cut_list.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "ilme/model/atomic_file.hpp"
#include "ilme/model/csv.hpp"

namespace ilme::pipeline {

namespace {

std::string readAll(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw InputError(path.string() + ": no such cut list; check the path");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

std::string formatSeconds(std::int64_t ms) {
  return formatFixed(static_cast<double>(ms) / 1000.0, 3) + " s";
}

double parseSeconds(const std::string& text, const std::string& where, const char* column) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(value) || value < 0) {
    throw InputError(where + column + " '" + text + "' is not a time in seconds");
  }
  return value;
}

// True if the text holds an EDL timecode "hh:mm:ss:ff" (or ';' before the frames, drop frame).
// A plain scan: std::regex_search over a whole file is slow and recursive on long input.
bool containsTimecode(const std::string& text) {
  const auto digits = [&](std::size_t at) {
    return std::isdigit(static_cast<unsigned char>(text[at])) &&
           std::isdigit(static_cast<unsigned char>(text[at + 1]));
  };
  for (std::size_t i = 0; i + 11 <= text.size(); ++i) {
    if (digits(i) && text[i + 2] == ':' && digits(i + 3) && text[i + 5] == ':' && digits(i + 6) &&
        (text[i + 8] == ':' || text[i + 8] == ';') && digits(i + 9)) {
      return true;
    }
  }
  return false;
}

}  // namespace

void CutList::validate(const std::string& source) const {
  if (takes.empty()) throw InputError(source + ": the cut list has no takes");
  std::set<std::string> names;
  for (const Take& take : takes) {
    if (take.name.empty()) throw InputError(source + ": a take has no name");
    if (!names.insert(take.name).second) {
      throw InputError(source + ": take name '" + take.name + "' is used twice");
    }
    if (take.end_ms <= take.start_ms) {
      throw InputError(source + ": take '" + take.name + "' ends (" + formatSeconds(take.end_ms) +
                       ") before it starts (" + formatSeconds(take.start_ms) + ")");
    }
  }
  std::vector<const Take*> sorted;
  for (const Take& take : takes) sorted.push_back(&take);
  std::sort(sorted.begin(), sorted.end(),
            [](const Take* a, const Take* b) { return a->start_ms < b->start_ms; });
  for (std::size_t i = 1; i < sorted.size(); ++i) {
    if (sorted[i]->start_ms < sorted[i - 1]->end_ms) {
      throw InputError(source + ": takes '" + sorted[i - 1]->name + "' and '" + sorted[i]->name +
                       "' overlap (" + formatSeconds(sorted[i]->start_ms) + " to " +
                       formatSeconds(sorted[i - 1]->end_ms) + "); move one edge");
    }
  }
}

void CutList::checkWithin(std::int64_t video_duration_ms, const std::string& source) const {
  for (const Take& take : takes) {
    if (take.end_ms > video_duration_ms) {
      throw InputError(source + ": take '" + take.name + "' ends at " + formatSeconds(take.end_ms) +
                       ", after the end of the video (" + formatSeconds(video_duration_ms) + ")");
    }
  }
}

CutList parseCutListCsv(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  CutList list;
  while (std::getline(in, line)) {
    ++line_number;
    if (line_number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (trim(line).empty()) continue;
    const std::vector<std::string> fields = splitCsvLine(trim(line));
    const std::string where = source + ":" + std::to_string(line_number) + ": ";
    if (!header_seen) {
      header_seen = true;
      if (fields != std::vector<std::string>{"name", "start", "end"}) {
        throw InputError(where + "the header must be 'name,start,end' (seconds)");
      }
      continue;
    }
    if (fields.size() != 3) {
      throw InputError(where + "has " + std::to_string(fields.size()) +
                       " fields; a cut is name,start,end");
    }
    Take take;
    take.name = fields[0];
    take.start_ms = std::llround(parseSeconds(fields[1], where, "start") * 1000.0);
    take.end_ms = std::llround(parseSeconds(fields[2], where, "end") * 1000.0);
    list.takes.push_back(std::move(take));
  }
  list.validate(source);
  return list;
}

std::int64_t timecodeToMs(const std::string& timecode, double fps, const std::string& where) {
  static const std::regex pattern(R"(^(\d{2}):(\d{2}):(\d{2})([:;.,])(\d{2,3})$)");
  std::smatch m;
  if (!std::regex_match(timecode, m, pattern)) {
    throw InputError(where + "'" + timecode + "' is not a timecode HH:MM:SS:FF");
  }
  if (!(fps > 0))
    throw InputError(where + "the video's frame rate is unknown; EDL timecodes need it");
  const int hours = std::stoi(m[1]), minutes = std::stoi(m[2]), seconds = std::stoi(m[3]);
  const int frames = std::stoi(m[5]);
  const bool drop_frame = m[4] == ";" || m[4] == ",";
  const int nominal = static_cast<int>(std::lround(fps));
  if (frames >= nominal || minutes > 59 || seconds > 59) {
    throw InputError(where + "'" + timecode + "' is out of range at " + formatFixed(fps, 3) +
                     " fps");
  }
  std::int64_t frame_number =
      ((static_cast<std::int64_t>(hours) * 60 + minutes) * 60 + seconds) * nominal + frames;
  if (drop_frame) {
    // SMPTE drop-frame: frame numbers 0 and 1 (0-3 at 59.94) are skipped each minute except
    // every tenth minute.
    const int dropped = nominal / 30 * 2;
    const std::int64_t total_minutes = static_cast<std::int64_t>(hours) * 60 + minutes;
    frame_number -= dropped * (total_minutes - total_minutes / 10);
  }
  return std::llround(static_cast<double>(frame_number) * 1000.0 / fps);
}

CutList parseEdl(const std::string& text, double video_fps, const std::string& source) {
  static const std::regex event(
      R"(^\s*(\d{3,6})\s+(\S+)\s+(\S+)\s+(\S+)(?:\s+\d+)?\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$)");
  static const std::regex clip_name(R"(^\s*\*\s*(?:FROM CLIP NAME|LOC)\s*:\s*(.*)$)");
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  CutList list;
  std::vector<std::string> event_numbers;
  bool named = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = source + ":" + std::to_string(line_number) + ": ";
    std::smatch m;
    if (std::regex_match(line, m, event)) {
      const std::string track = m[3];
      if (track.find('V') == std::string::npos && track != "B") continue;  // audio-only events
      Take take;
      take.name = "event_" + std::string(m[1]);
      take.start_ms = timecodeToMs(m[5], video_fps, where);
      take.end_ms = timecodeToMs(m[6], video_fps, where);
      list.takes.push_back(std::move(take));
      event_numbers.push_back(m[1]);
      named = false;
    } else if (std::regex_match(line, m, clip_name)) {
      if (!list.takes.empty() && !named) {
        const std::string name = trim(m[1]);
        if (!name.empty()) list.takes.back().name = name;
        named = true;
      }
    }
  }
  if (list.takes.empty()) {
    throw InputError(source + ": no video events found; is this a CMX 3600 EDL?");
  }
  // Several events cut from one source clip share its name: number them apart.
  std::map<std::string, int> uses;
  for (const Take& take : list.takes) ++uses[take.name];
  for (std::size_t i = 0; i < list.takes.size(); ++i) {
    if (uses[list.takes[i].name] > 1) list.takes[i].name += "_" + event_numbers[i];
  }
  list.validate(source);
  return list;
}

std::string msToTimecode(std::int64_t ms, double fps) {
  const int nominal = std::max(1, static_cast<int>(std::lround(fps)));
  const std::int64_t frame =
      std::llround(static_cast<double>(std::max<std::int64_t>(ms, 0)) * fps / 1000.0);
  const std::int64_t seconds = frame / nominal;
  std::ostringstream text;
  text << std::setfill('0') << std::setw(2) << seconds / 3600 << ':' << std::setw(2)
       << seconds / 60 % 60 << ':' << std::setw(2) << seconds % 60 << ':' << std::setw(2)
       << frame % nominal;
  return text.str();
}

std::string cutListToCsv(const CutList& cuts, const std::string& source) {
  cuts.validate(source);
  std::string out = "name,start,end\n";
  for (const Take& take : cuts.takes) {
    if (take.name.find_first_of(",\"\r\n") != std::string::npos) {
      throw InputError(source + ": take '" + take.name +
                       "' has a comma, quote or line break, which a CSV cut list cannot hold; "
                       "rename the take");
    }
    out += take.name + "," + formatFixed(static_cast<double>(take.start_ms) / 1000.0, 3) + "," +
           formatFixed(static_cast<double>(take.end_ms) / 1000.0, 3) + "\n";
  }
  return out;
}

std::string cutListToEdl(const CutList& cuts, double video_fps, const std::string& title,
                         const std::string& source) {
  cuts.validate(source);
  if (!(video_fps > 0)) {
    throw InputError(source + ": the video's frame rate is unknown; an EDL needs it");
  }
  std::string out = "TITLE: " + (title.empty() ? std::string("ilme takes") : title) + "\n";
  out += "FCM: NON-DROP FRAME\n\n";
  std::int64_t record_ms = 0;
  int event = 0;
  for (const Take& take : cuts.takes) {
    if (take.name.find_first_of("\r\n") != std::string::npos) {
      throw InputError(source + ": take '" + take.name + "' has a line break; rename the take");
    }
    std::ostringstream number;
    number << std::setfill('0') << std::setw(3) << ++event;
    out += number.str() + "  AX       V     C        " + msToTimecode(take.start_ms, video_fps) +
           " " + msToTimecode(take.end_ms, video_fps) + " " + msToTimecode(record_ms, video_fps) +
           " " + msToTimecode(record_ms + take.durationMs(), video_fps) + "\n";
    out += "* FROM CLIP NAME: " + take.name + "\n\n";
    record_ms += take.durationMs();
  }
  return out;
}

void writeCutList(const CutList& cuts, const std::filesystem::path& path, double video_fps) {
  std::error_code ec;
  bool edl = false;
  if (std::filesystem::exists(path, ec)) {
    const std::string text = readAll(path);
    edl = text.find("TITLE:") != std::string::npos || containsTimecode(text);
  } else {
    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    edl = extension == ".edl";
  }
  const std::string text = edl ? cutListToEdl(cuts, video_fps, path.stem().string(), path.string())
                               : cutListToCsv(cuts, path.string());
  writeFileAtomically(path, [&](std::ostream& out) { out << text; });
}

CutList readCutList(const std::filesystem::path& path, double video_fps) {
  const std::string text = readAll(path);
  const std::string source = path.string();
  const bool looks_like_edl = text.find("TITLE:") != std::string::npos || containsTimecode(text);
  if (looks_like_edl) return parseEdl(text, video_fps, source);
  return parseCutListCsv(text, source);
}

}  // namespace ilme::pipeline
