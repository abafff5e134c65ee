// FaceRenderer: the picture a helmet phone takes of a face wearing reflective markers.
//
// A dim face lit from the camera (an ellipsoid shaded by the angle to the lens, a skin texture,
// nose, eyes, brows, lips), markers of a MarkerLayout as small bright soft-edged blobs, the mouth
// opening with bright teeth just above the lower lip, glints in the eyes, a lighting gradient,
// sensor noise, and a small helmet wobble (the whole face shifts and rotates by a few px and
// degrees). Markers are smeared along their path during the exposure (motion blur).
//
// Geometry: a marker at neutral position (u, v) in face units (layout.hpp) sits at
//   image = wobble(t) * (centre + scale * (u + du, v + dv))
// where (du, dv) is the expression's displacement (faceDisplacement) and scale is
// 0.5 * min(width, height) * face_scale pixels per face unit.
//
// Truth: each marker's position is the exact intensity-weighted centre of the blob as rendered
// (the mean of its exposure sub-sample centres; every sub-sample is an isotropic Gaussian of equal
// weight), in displayed-image pixels with pixel centres at integer + 0.5 (docs/formats.md).
// The area is the count of pixels the marker brightens by at least 64 luma levels.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "ilme/markers/layout.hpp"
#include "ilme/model/status.hpp"
#include "ilme/synth/script.hpp"

namespace ilme::synth {

// Hazards of real footage the tracker was not tuned to (issue 11), off by default:
//  - teeth as rows of separate bright blobs (upper row under the upper lip, lower row riding on
//    the jaw 10..25 px at 720p above the lower-lip tape), each 0.5..1.5x a tape piece's area,
//    luma 150..225 (normal) or 190..245 (hard) against the tape's saturated 255, shown as the jaw
//    opens; while the lower lip is tucked (hidden) the jaw stays a little open and the lower row
//    shows just above where the tape was;
//  - rectangular tape pieces at random angles, aspects and sizes;
//  - a shiny nose tip about 20 px (at 720p) beside the control marker, brighter eye glints;
//  - per-actor placement off the layout's nominal positions (up to 12 % / 25 % of the face's
//    size for brows and cheeks, less on the lips; in `hard` the control marker sits 0.2 face
//    units lower, on the nose);
//  - vignetting and a helmet wobble with scale (rotation and shift come from wobble_px/deg).
// The capture's conditions that go with them (wobble, noise, blur, bitrate) are set by
// applyHazardPreset (capture.hpp).
enum class Hazards { none, normal, hard };

struct FaceRenderOptions {
  int width = 1280;                 // displayed image width, px (even)
  int height = 720;                 // displayed image height, px (even)
  std::uint64_t seed = 1;           // skin texture, marker sizes, wobble, noise
  double face_scale = 1.0;          // face size relative to the default (1 face unit =
                                    // 0.5 * min(width, height) px); 0.6..1.3 keeps it in view
  double face_luma = 72.0;          // skin brightness facing the camera, luma levels 0..255;
                                    // phones with the exposure dropped for the tape: 40..90
  double lighting_gradient = 0.3;   // 0 even light .. 1 one side half as bright; uneven LED light
  double noise_luma = 2.0;          // sensor noise, standard deviation in luma levels; 0..8
  double marker_size = 1.0;         // marker blob size factor (1 = about 150 px2 at 720p)
  double marker_gain = 1.4;         // peak marker brightness over white (>1 saturates the core)
  double exposure_ms = 10.0;        // shutter time: markers smear along their motion over it;
                                    // 0 = sharp
  double wobble_px = 2.5;           // helmet wobble amplitude at 720p (scales with resolution)
  double wobble_deg = 1.5;          // helmet wobble rotation amplitude, degrees
  Hazards hazards = Hazards::none;  // see Hazards above
  Status validate() const;
};

// What was rendered for one marker in one frame.
struct MarkerTruth {
  double x = 0.0;  // displayed-image pixels, pixel centres at integer + 0.5
  double y = 0.0;
  double area_px2 = 0.0;  // 0 when hidden
  bool hidden = false;
};

// The expression's displacement of a face point (u, v) (face units) and its marker size factor.
struct FacePointMotion {
  double du = 0.0;
  double dv = 0.0;
  double size = 1.0;
};
FacePointMotion faceDisplacement(double u, double v, const Expression& expression);

class FaceRenderer {
 public:
  // Prepares the static face (texture, shading) at the output size. Throws InputError when the
  // options are invalid.
  FaceRenderer(const FaceRenderOptions& options, const markers::MarkerLayout& layout,
               const CaptureScript& script);
  ~FaceRenderer();
  FaceRenderer(const FaceRenderer&) = delete;
  FaceRenderer& operator=(const FaceRenderer&) = delete;

  // Renders the displayed luma picture at time t_s (width * height bytes, row-major) and the
  // truth of every layout marker, in layout order. `frame_index` picks the noise pattern.
  void render(double t_s, std::int64_t frame_index, std::uint8_t* luma,
              std::vector<MarkerTruth>& truth);

  // The chroma planes (half width, half height) of the displayed picture: a static skin tint.
  const std::vector<std::uint8_t>& chromaU() const;
  const std::vector<std::uint8_t>& chromaV() const;

  const FaceRenderOptions& options() const;
  double pixelsPerFaceUnit() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ilme::synth
