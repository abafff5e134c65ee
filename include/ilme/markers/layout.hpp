// MarkerLayout: which markers a face carries (the layout file, docs/formats.md).
//
// Positions in a layout are nominal neutral positions in *face units*: origin at the (first)
// control marker, +x toward the actor's left (image right when the camera faces the actor and the
// image is not mirrored), +y toward the chin, 1.0 = the control-to-chin distance. They let
// identification and the synthetic generator know roughly where each marker sits; calibration
// measures the real positions per actor.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ilme/model/status.hpp"

namespace ilme::markers {

enum class FaceRegion { upper, lower };  // above / below the control marker (thesis §5)
enum class FaceSide { right, centre, left };  // the actor's own side

struct MarkerSpec {
  std::string id;     // unique, used in every file (tracks CSV `marker` column, rigs)
  std::string label;  // for people ("Brow right A")
  FaceRegion region = FaceRegion::upper;
  FaceSide side = FaceSide::centre;
  double neutral_x = 0.0;  // face units, see above
  double neutral_y = 0.0;
};

struct MarkerLayout {
  std::string name;
  std::string description;
  std::vector<MarkerSpec> markers;
  // One control marker (thesis #3), or two to also cancel camera roll and distance wobble.
  std::vector<std::string> control_markers;

  std::size_t size() const { return markers.size(); }
  std::optional<std::size_t> find(std::string_view id) const;
  // Index of a marker; throws InputError naming the layout and the id.
  std::size_t indexOf(std::string_view id) const;
  std::vector<std::string> ids() const;

  // Unique non-empty ids, at least 3 markers, 1 or 2 control markers that are in the layout.
  Status validate() const;
};

// Reads a layout file; throws InputError naming the file and the problem.
MarkerLayout loadMarkerLayout(const std::filesystem::path& path);
// Parses layout JSON; `source` names it in messages.
MarkerLayout parseMarkerLayout(const std::string& json, const std::string& source);
// The layout as JSON text (what loadMarkerLayout reads back).
std::string markerLayoutToJson(const MarkerLayout& layout);

// The thesis's twelve markers (assets/layouts/thesis-12.json).
MarkerLayout defaultMarkerLayout();

std::string_view toString(FaceRegion region);
std::string_view toString(FaceSide side);

}  // namespace ilme::markers
