// Cut lists: which spans of the footage become takes (thesis §3.5).
//
// Two forms are read:
//  - CSV `name,start,end` with times in seconds on the video's time base (decimals allowed);
//  - CMX 3600 EDL, what video editors export: each event's source in / out timecodes become a
//    take, named by the event's `* FROM CLIP NAME:` (or `* LOC:`) comment, else `event_NNN`.
//    Timecodes are HH:MM:SS:FF at the video's frame rate; `;` before the frames marks drop-frame
//    (29.97 / 59.94), honoured.
// Takes are kept in the file's order; overlapping takes, empty spans and duplicate names are
// errors naming the takes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "ilme/model/status.hpp"

namespace ilme::pipeline {

struct Take {
  std::string name;
  std::int64_t start_ms = 0;  // inclusive, video time base
  std::int64_t end_ms = 0;    // exclusive
  std::int64_t durationMs() const { return end_ms - start_ms; }
};

struct CutList {
  std::vector<Take> takes;

  // Non-empty, unique names, start < end, no two takes overlapping; `source` names the file.
  void validate(const std::string& source) const;
  // Throws InputError naming the take when one ends after `video_duration_ms`.
  void checkWithin(std::int64_t video_duration_ms, const std::string& source) const;
};

// Reads a CSV or an EDL (chosen by the file's content); `video_fps` is the frame rate for EDL
// timecodes (ignored for CSV). Throws InputError naming the file and line.
CutList readCutList(const std::filesystem::path& path, double video_fps);
CutList parseCutListCsv(const std::string& text, const std::string& source);
CutList parseEdl(const std::string& text, double video_fps, const std::string& source);

// Writers (the studio's takes edited on the timeline go back into the project's cut list file).
// CSV: `name,start,end` in seconds (to the millisecond, trailing zeros left out); a name with a comma, a quote or a line break
// cannot be written (InputError naming the take: rename it). EDL: CMX 3600, one video event per
// take (source in/out = the take, record times one after another), `* FROM CLIP NAME: NAME`
// under each; non-drop timecodes at round(fps) frames per second, frame numbers at `fps`
// (times round to the nearest frame, as the reader reads them back). Both validate the list.
std::string cutListToCsv(const CutList& cuts, const std::string& source);
std::string cutListToEdl(const CutList& cuts, double video_fps, const std::string& title,
                         const std::string& source);
// Writes `cuts` to `path` atomically, as an EDL when the file there now reads as one (or, new,
// when its extension is .edl), else as CSV.
void writeCutList(const CutList& cuts, const std::filesystem::path& path, double video_fps);
// milliseconds -> HH:MM:SS:FF at `fps` (non-drop, round(fps) frames a second), the nearest frame.
std::string msToTimecode(std::int64_t ms, double fps);

// HH:MM:SS:FF (or HH:MM:SS;FF for drop-frame) at `fps` -> milliseconds, rounded to the nearest.
// Throws InputError (with `where` as the prefix) for a malformed timecode.
std::int64_t timecodeToMs(const std::string& timecode, double fps, const std::string& where);

}  // namespace ilme::pipeline
