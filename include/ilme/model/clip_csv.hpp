// Clips as CSV files (docs/formats.md).
//
// Tracks CSV, one row per marker per frame:  frame,time_ms,marker,x,y,area,state
//   The clip has three channels per marker, `MARKER.x`, `MARKER.y`, `MARKER.area`, in marker
//   order; state is found | interpolated | lost | hidden (`found` is ValueState::observed).
//   Pixel coordinates in the displayed (rotation-applied) image, origin top-left.
// Wide CSV, one row per frame:  time_ms,CHANNEL,CHANNEL,...
//   Values only: a real value is written as a number, any other as an empty cell, which reads
//   back as `missing`. Use the tracks CSV where lost / interpolated states matter.
// Both write numbers in their shortest exact form, so a write followed by a read gives the same
// values bit for bit. Writes are atomic.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "ilme/model/clip.hpp"

namespace ilme {

// The marker names of a tracks clip (channels in `M.x, M.y, M.area` triples); throws
// std::invalid_argument if the layout is not of that shape.
std::vector<std::string> trackMarkers(const ChannelLayout& layout);
// The layout of a tracks clip for these markers.
ChannelLayout tracksLayout(const std::vector<std::string>& markers);

void writeTracksCsv(const Clip& tracks, const std::filesystem::path& path);
// Throws InputError naming the file and line for a wrong header, a non-number, an unknown state,
// a frame missing a marker, or times that do not increase.
Clip readTracksCsv(const std::filesystem::path& path);
// The same from a tracks CSV's text in memory; `name` stands for the file in messages.
Clip parseTracksCsv(const std::string& text, const std::string& name);

void writeWideCsv(const Clip& clip, const std::filesystem::path& path);
Clip readWideCsv(const std::filesystem::path& path);
Clip parseWideCsv(const std::string& text, const std::string& name);

}  // namespace ilme
