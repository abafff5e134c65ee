// The .ilmeanim file as a game reads it through the runtime library (it runs inside games, and
// reports errors as a Result, never an exception): decode, then sample every take across and
// beyond its length as a game's clock would.
#include <cstddef>
#include <cstdint>

#include "ilme/runtime/animation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ilme::runtime::Animation animation;
  const ilme::runtime::Result result = ilme::runtime::decodeAnimation(data, size, animation);
  if (!result) return 0;
  ilme::runtime::Pose pose = ilme::runtime::makePose(animation);
  for (const ilme::runtime::Take& take : animation.takes) {
    ilme::runtime::SampleCursor cursor;
    const double length = take.durationMs();
    for (double t :
         {-1e9, -1.0, 0.0, 0.5, length * 0.25, length * 0.5, length, length + 1.0, 1e12}) {
      ilme::runtime::sample(take, t, pose, &cursor);
      ilme::runtime::sample(take, t, pose, nullptr, ilme::runtime::RotationInterpolation::slerp);
      ilme::runtime::sampleHead(take, t, &cursor);
    }
  }
  return 0;
}
