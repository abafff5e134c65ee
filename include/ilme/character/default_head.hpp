// Ilme's default head: a stylized, rigged head made entirely by code (no binary asset of unknown
// origin). The exporters use it for glTF, the preview renders it, and `ilme_make_default_head`
// writes it as assets/models/default_head.b3d at build time.
//
// Geometry (head frame, metres): the neck's base is at the origin, the top of the skull about
// 0.30 m up, the face looks toward +Z. A deformed surface of revolution with a nose, brow ridge,
// eye sockets, cheeks, chin, ears and lips; two eyeballs (white and iris parts); a dark mouth
// cavity that shows when the jaw opens, because the lips are cut apart along the mouth line.
//
// Skeleton: exactly defaultRigBones() (character.hpp), every rest rotation identity, so a bone's
// local axes are the head frame's. The jaw's origin is the jaw hinge, below and in front of the
// ears: a positive rotation about +X opens the mouth (the chin goes down and back). The face bones
// sit on the skin at their markers' places.
//
// Weights: smooth falloffs (at most four bones per vertex, normalized): the neck below the jaw
// line, the jaw below the mouth line, each face bone around its place, the head elsewhere; the lips
// part exactly at the mouth line (upper lip: head side, lower lip: jaw side).
#pragma once

#include "ilme/character/character.hpp"
#include "ilme/model/status.hpp"

namespace ilme::character {

struct DefaultHeadOptions {
  // Vertices around the head (denser at the front). Default 36, about 2.7k triangles in all;
  // 24 gives a cruder head (about 1.9k), 48 a smoother one (about 3.5k).
  int segments = 36;
  // Add the 52 ARKit morph targets (defaultHeadMorphNames(), Live Link names) to the parts they
  // move; default false (the bone-driven head of the earlier exports).
  bool arkit_morphs = false;
  Status validate() const;
};

// The default head's morph target names when arkit_morphs is on: the 52 ARKit blendshapes in
// Live Link Face's column order (EyeBlinkLeft ... TongueOut).
const std::vector<std::string>& defaultHeadMorphNames();
// Adds them to a default head (made by makeDefaultHead): each shape is the skin's offset under a
// pose of the head's own face bones at the extent the Live Link export counts as a full 1.0
// (JawOpen = the jaw 25 degrees open, MouthSmileLeft = the left corner 8 mm up and 3 mm out, ...);
// the eye shapes close, widen or turn the eyeballs about their centres.
void addArkitMorphs(Character& head);

// The default head. Deterministic: the same options give the same character, bit for bit.
Character makeDefaultHead(const DefaultHeadOptions& options = {});

}  // namespace ilme::character
