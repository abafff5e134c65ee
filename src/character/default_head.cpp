#include "ilme/character/default_head.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace ilme::character {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Bone indices in defaultRigBones() order.
enum BoneId : int {
  kNeck,
  kHead,
  kBrowRightInner,
  kBrowRightOuter,
  kBrowLeftInner,
  kBrowLeftOuter,
  kCheekLeft,
  kCheekRight,
  kLipUpper,
  kMouthLeft,
  kMouthRight,
  kJaw,
  kLipLower,
  kChin,
  kBoneCount
};

enum MaterialId : int { kSkin, kLips, kEyeWhite, kIris, kMouth };

// Heights (m above the neck's base) of the landmarks the shape, the rig and the weights share.
constexpr double kMouthY = 0.135;          // the mouth line, where the lips part
constexpr double kMouthHalfWidth = 0.022;  // the lips are cut apart where |x| is below this
constexpr double kDomeStartY = 0.240;      // above this the skull closes as an ellipsoidal dome
constexpr double kDomeHeight = 0.066;

double smoothstep(double edge0, double edge1, double x) {
  const double t = std::clamp((x - edge0) / (edge1 - edge0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double gauss(double d, double sigma) { return std::exp(-0.5 * d * d / (sigma * sigma)); }

// The head's horizontal cross-section at one height: half-widths to the side, the front and the
// back, and the centre's z.
struct Section {
  double side, front, back, cz;
};

struct ProfileRow {
  double y;
  Section s;
};

// The profile from the neck's base to the start of the dome (metres).
constexpr ProfileRow kProfile[] = {
    {0.000, {0.052, 0.048, 0.052, -0.015}}, {0.060, {0.048, 0.046, 0.050, -0.012}},
    {0.085, {0.052, 0.055, 0.056, -0.010}}, {0.100, {0.062, 0.074, 0.068, -0.005}},
    {0.115, {0.068, 0.087, 0.080, 0.000}},  {0.135, {0.072, 0.092, 0.088, 0.000}},
    {0.160, {0.076, 0.093, 0.093, 0.000}},  {0.190, {0.079, 0.091, 0.097, 0.000}},
    {0.215, {0.080, 0.090, 0.099, 0.000}},  {0.240, {0.079, 0.087, 0.100, 0.000}},
};
constexpr int kProfileRows = sizeof(kProfile) / sizeof(kProfile[0]);

// Cubic Hermite interpolation of the profile with Catmull-Rom tangents (C1, no kinks).
Section profileAt(double y) {
  y = std::clamp(y, kProfile[0].y, kProfile[kProfileRows - 1].y);
  int i = 0;
  while (i < kProfileRows - 2 && y > kProfile[i + 1].y) ++i;
  const auto value = [](int row, int field) {
    const Section& s = kProfile[row].s;
    return field == 0 ? s.side : field == 1 ? s.front : field == 2 ? s.back : s.cz;
  };
  const auto tangent = [&value](int row, int field) {
    const int a = std::max(row - 1, 0);
    const int b = std::min(row + 1, kProfileRows - 1);
    return (value(b, field) - value(a, field)) / (kProfile[b].y - kProfile[a].y);
  };
  const double h = kProfile[i + 1].y - kProfile[i].y;
  const double t = (y - kProfile[i].y) / h;
  const double h00 = 2 * t * t * t - 3 * t * t + 1, h10 = t * t * t - 2 * t * t + t;
  const double h01 = -2 * t * t * t + 3 * t * t, h11 = t * t * t - t * t;
  double out[4];
  for (int f = 0; f < 4; ++f) {
    out[f] = h00 * value(i, f) + h10 * h * tangent(i, f) + h01 * value(i + 1, f) +
             h11 * h * tangent(i + 1, f);
  }
  return {out[0], out[1], out[2], out[3]};
}

Section sectionAt(double y) {
  if (y <= kDomeStartY) return profileAt(y);
  Section s = profileAt(kDomeStartY);
  const double u = std::min((y - kDomeStartY) / kDomeHeight, 1.0);
  const double e = std::sqrt(std::max(0.0, 1.0 - u * u));
  s.side *= e;
  s.front *= e;
  s.back *= e;
  return s;
}

// Segment angle: 0 looks forward (+Z), increasing toward +X (the actor's left); spaced densely at
// the front, where the face's detail is.
double segmentAngle(int k, int segments) {
  const double s = static_cast<double>(k) / segments;
  return 2.0 * kPi * s - 0.55 * std::sin(2.0 * kPi * s);
}

struct SurfacePoint {
  glm::dvec3 position;
  glm::dvec3 outward;  // horizontal outward direction, along which features are displaced
};

SurfacePoint basePoint(double y, double alpha) {
  const Section s = sectionAt(y);
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  const double depth = ca >= 0.0 ? s.front : s.back;
  const glm::dvec3 p(s.side * sa, y, s.cz + depth * ca);
  glm::dvec3 n(sa / std::max(s.side, 1e-6), 0.0, ca / std::max(depth, 1e-6));
  n = glm::normalize(n);
  return {p, n};
}

// Outward displacement (m) that carves the face's features into the base shape.
double featureDisplacement(const glm::dvec3& p, double alpha) {
  const double ca = std::cos(alpha), sa = std::sin(alpha);
  const double front = smoothstep(0.0, 0.5, ca);
  const double x = p.x, ax = std::abs(p.x), y = p.y;
  const double lip_span = 1.0 - smoothstep(0.018, 0.027, ax);
  double d = 0.0;
  // Nose: a ridge from the bridge down to the tip, with two nostril wings.
  const double nose_width = 0.009 - 0.003 * smoothstep(0.165, 0.200, y);
  d += front * (0.020 * gauss(y - 0.166, 0.008) + 0.009 * gauss(y - 0.192, 0.014)) *
       gauss(x, nose_width);
  d += front * 0.006 * gauss(ax - 0.011, 0.005) * gauss(y - 0.160, 0.005);
  // Brow ridge, eye sockets, cheeks.
  d += front * 0.006 * gauss(y - 0.226, 0.006) * (1.0 - smoothstep(0.055, 0.070, ax));
  d -= front * 0.011 * gauss(ax - 0.032, 0.012) * gauss(y - 0.204, 0.009);
  d += front * 0.009 * gauss(ax - 0.046, 0.015) * gauss(y - 0.170, 0.013);
  // Lips with a crease along the mouth line; the chin.
  d += front * lip_span * 0.0065 * (gauss(y - 0.1405, 0.0045) + gauss(y - 0.1295, 0.0045));
  d -= front * lip_span * 0.003 * gauss(y - kMouthY, 0.002);
  d += front * 0.010 * gauss(x, 0.016) * gauss(y - 0.108, 0.009);
  // Ears, on the sides.
  const double side = smoothstep(0.6, 0.95, std::abs(sa));
  const double z_rel = p.z - sectionAt(y).cz;
  d += side * 0.013 * gauss(z_rel + 0.005, 0.013) * gauss(y - 0.190, 0.018);
  return d;
}

glm::dvec3 surfaceAt(double y, double alpha) {
  const SurfacePoint base = basePoint(y, alpha);
  return base.position + featureDisplacement(base.position, alpha) * base.outward;
}

// The skin point in front of the face at lateral offset x (front half of the head).
glm::dvec3 faceSurface(double x, double y) {
  const double alpha = std::asin(std::clamp(x / sectionAt(y).side, -1.0, 1.0));
  return surfaceAt(y, alpha);
}

// Rest positions of the bones in the model frame.
std::array<glm::dvec3, kBoneCount> boneModelPositions() {
  std::array<glm::dvec3, kBoneCount> p{};
  const glm::dvec3 inset(0.0, 0.0, -0.003);  // face bones sit just under the skin
  p[kNeck] = {0.0, 0.020, -0.010};
  p[kHead] = {0.0, 0.105, -0.010};
  p[kJaw] = {0.0, 0.172, 0.000};
  p[kBrowRightInner] = faceSurface(-0.016, 0.227) + inset;
  p[kBrowRightOuter] = faceSurface(-0.045, 0.226) + inset;
  p[kBrowLeftInner] = faceSurface(0.016, 0.227) + inset;
  p[kBrowLeftOuter] = faceSurface(0.045, 0.226) + inset;
  p[kCheekLeft] = faceSurface(0.046, 0.170) + inset;
  p[kCheekRight] = faceSurface(-0.046, 0.170) + inset;
  p[kLipUpper] = faceSurface(0.0, 0.1405) + inset;
  p[kLipLower] = faceSurface(0.0, 0.1295) + inset;
  p[kMouthLeft] = faceSurface(0.024, kMouthY) + inset;
  p[kMouthRight] = faceSurface(-0.024, kMouthY) + inset;
  p[kChin] = faceSurface(0.0, 0.106) + inset;
  return p;
}

constexpr int kParents[kBoneCount] = {-1,    kNeck, kHead, kHead, kHead, kHead, kHead,
                                      kHead, kHead, kHead, kHead, kHead, kJaw,  kJaw};

using Weights = std::array<double, kBoneCount>;

// Which side of the mouth line a vertex on it belongs to.
enum class LipSide { automatic, upper, lower };

double ellipticGauss(const glm::dvec3& p, const glm::dvec3& centre, const glm::dvec3& sigma) {
  const glm::dvec3 d = (p - centre) / sigma;
  return std::exp(-0.5 * glm::dot(d, d));
}

Weights skinWeights(const glm::dvec3& p, LipSide lip_side,
                    const std::array<glm::dvec3, kBoneCount>& bones) {
  Weights w{};
  const double neck = 1.0 - smoothstep(0.070, 0.100, p.y);
  // The jaw carries the face below the mouth line: exactly so between the lips, smoothly over the
  // cheeks beyond the mouth corners; nothing behind the hinge or on the throat.
  const bool lower =
      lip_side == LipSide::lower || (lip_side == LipSide::automatic && p.y < kMouthY);
  const double in_mouth = 1.0 - smoothstep(0.020, 0.032, std::abs(p.x));
  const double below = smoothstep(kMouthY + 0.006, kMouthY - 0.014, p.y);
  const double vertical = in_mouth * (lower ? 1.0 : 0.0) + (1.0 - in_mouth) * below;
  const double forward = smoothstep(-0.015, 0.035, p.z);
  double jaw = forward * vertical * (1.0 - neck);
  double head = std::max(0.0, 1.0 - neck - jaw);

  // Mouth corners take their share from both the head and the jaw.
  const glm::dvec3 corner_sigma(0.008, 0.007, 0.02);
  for (int b : {kMouthLeft, kMouthRight}) {
    const double g = ellipticGauss(p, bones[b], corner_sigma);
    w[b] = g * (head + jaw);
    head *= 1.0 - g;
    jaw *= 1.0 - g;
  }
  // Other face bones take theirs from their parent's share; overlapping falloffs are scaled so
  // they never take more than the whole share.
  const auto share = [&](std::initializer_list<std::pair<int, glm::dvec3>> children,
                         double& parent_share) {
    double raw[kBoneCount] = {};
    double sum = 0.0;
    for (const auto& [bone, sigma] : children) {
      raw[bone] = ellipticGauss(p, bones[bone], sigma);
      sum += raw[bone];
    }
    const double scale = sum > 1.0 ? 1.0 / sum : 1.0;
    for (const auto& [bone, sigma] : children) w[bone] = parent_share * raw[bone] * scale;
    parent_share *= 1.0 - sum * scale;
  };
  const glm::dvec3 brow_sigma(0.011, 0.009, 0.02), cheek_sigma(0.016, 0.014, 0.03),
      lip_sigma(0.013, 0.006, 0.02), chin_sigma(0.014, 0.010, 0.03);
  share({{kBrowRightInner, brow_sigma},
         {kBrowRightOuter, brow_sigma},
         {kBrowLeftInner, brow_sigma},
         {kBrowLeftOuter, brow_sigma},
         {kCheekLeft, cheek_sigma},
         {kCheekRight, cheek_sigma},
         {kLipUpper, lip_sigma}},
        head);
  share({{kLipLower, lip_sigma}, {kChin, chin_sigma}}, jaw);
  w[kNeck] = neck;
  w[kHead] = head;
  w[kJaw] = jaw;
  return w;
}

Weights single(int bone) {
  Weights w{};
  w[bone] = 1.0;
  return w;
}

// The four largest weights, normalized (ties go to the lower bone index).
void packWeights(const Weights& w, Vertex& vertex) {
  std::array<int, kBoneCount> order{};
  for (int i = 0; i < kBoneCount; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&w](int a, int b) { return w[a] > w[b]; });
  double sum = 0.0;
  for (int k = 0; k < 4; ++k) sum += w[order[k]];
  for (int k = 0; k < 4; ++k) {
    const bool used = w[order[k]] > 1e-4 * sum;
    vertex.joints[k] = used ? static_cast<std::uint16_t>(order[k]) : 0;
    vertex.weights[k] = used ? static_cast<float>(w[order[k]] / sum) : 0.0f;
  }
  // Renormalize in float so the stored weights sum to 1 as exactly as float allows.
  float total = 0.0f;
  for (float x : vertex.weights) total += x;
  for (float& x : vertex.weights) x /= total;
}

struct Triangle {
  std::uint32_t a, b, c;
  int material;
};

// All vertices of the head in one list; split into one Part per material at the end.
class Builder {
 public:
  std::uint32_t add(const glm::dvec3& position, const Weights& weights) {
    positions_.push_back(position);
    weights_.push_back(weights);
    return static_cast<std::uint32_t>(positions_.size() - 1);
  }
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, int material) {
    triangles_.push_back({a, b, c, material});
  }
  // Adds a triangle wound so that it faces away from `inside`.
  void triangleFacingAway(std::uint32_t a, std::uint32_t b, std::uint32_t c, int material,
                          const glm::dvec3& inside) {
    const glm::dvec3 n = glm::cross(positions_[b] - positions_[a], positions_[c] - positions_[a]);
    const glm::dvec3 centroid = (positions_[a] + positions_[b] + positions_[c]) / 3.0;
    if (glm::dot(n, centroid - inside) < 0.0) std::swap(b, c);
    triangle(a, b, c, material);
  }
  const glm::dvec3& position(std::uint32_t i) const { return positions_[i]; }
  std::vector<Triangle>& triangles() { return triangles_; }

  std::vector<Part> parts(const std::vector<Material>& materials) const {
    // Area-weighted vertex normals over all triangles of a vertex, whatever their material.
    std::vector<glm::dvec3> normals(positions_.size(), glm::dvec3(0.0));
    for (const Triangle& t : triangles_) {
      const glm::dvec3 n =
          glm::cross(positions_[t.b] - positions_[t.a], positions_[t.c] - positions_[t.a]);
      normals[t.a] += n;
      normals[t.b] += n;
      normals[t.c] += n;
    }
    std::vector<Part> out;
    for (std::size_t m = 0; m < materials.size(); ++m) {
      Part part;
      part.name = materials[m].name;
      part.material = static_cast<int>(m);
      std::vector<std::int64_t> local(positions_.size(), -1);
      for (const Triangle& t : triangles_) {
        if (t.material != static_cast<int>(m)) continue;
        std::array<std::uint32_t, 3> tri{};
        const std::uint32_t corners[3] = {t.a, t.b, t.c};
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t g = corners[k];
          if (local[g] < 0) {
            local[g] = static_cast<std::int64_t>(part.vertices.size());
            Vertex v;
            v.position_m = glm::vec3(positions_[g]);
            v.normal = glm::vec3(glm::normalize(normals[g]));
            packWeights(weights_[g], v);
            part.vertices.push_back(v);
          }
          tri[k] = static_cast<std::uint32_t>(local[g]);
        }
        part.triangles.push_back(tri);
      }
      if (!part.triangles.empty()) out.push_back(std::move(part));
    }
    return out;
  }

 private:
  std::vector<glm::dvec3> positions_;
  std::vector<Weights> weights_;
  std::vector<Triangle> triangles_;
};

// An ellipsoid (or a band of it) around `axis` +Z: rings at polar angles `thetas` (0 = the front
// pole, pi = the back pole; a pole angle makes a single vertex), `segments` around.
void addEllipsoid(Builder& builder, const glm::dvec3& centre, const glm::dvec3& radii,
                  const std::vector<double>& thetas, int segments, int material,
                  const std::function<Weights(const glm::dvec3&)>& weights) {
  std::vector<std::vector<std::uint32_t>> rings;
  for (double theta : thetas) {
    std::vector<std::uint32_t> ring;
    const bool pole = std::abs(std::sin(theta)) < 1e-9;
    const int count = pole ? 1 : segments;
    for (int k = 0; k < count; ++k) {
      const double phi = 2.0 * kPi * k / segments;
      const glm::dvec3 unit(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                            std::cos(theta));
      const glm::dvec3 p = centre + unit * radii;
      ring.push_back(builder.add(p, weights(p)));
    }
    rings.push_back(ring);
  }
  for (std::size_t r = 0; r + 1 < rings.size(); ++r) {
    const auto& a = rings[r];
    const auto& b = rings[r + 1];
    for (int k = 0; k < segments; ++k) {
      const int k1 = (k + 1) % segments;
      if (a.size() == 1) {
        builder.triangleFacingAway(a[0], b[k], b[k1], material, centre);
      } else if (b.size() == 1) {
        builder.triangleFacingAway(a[k], a[k1], b[0], material, centre);
      } else {
        builder.triangleFacingAway(a[k], a[k1], b[k1], material, centre);
        builder.triangleFacingAway(a[k], b[k1], b[k], material, centre);
      }
    }
  }
}

// Ring heights of the head surface (m): the neck, the face (dense around the mouth; kMouthY is
// one of them), then the dome, evenly spaced along its arc.
std::vector<double> ringHeights() {
  std::vector<double> ys = {0.000, 0.030, 0.060, 0.080,  0.092,   0.100,      0.107,
                            0.114, 0.120, 0.125, 0.1295, kMouthY, 0.1405,     0.146,
                            0.152, 0.158, 0.165, 0.172,  0.180,   0.188,      0.196,
                            0.204, 0.212, 0.220, 0.228,  0.234,   kDomeStartY};
  for (double deg : {12.0, 24.0, 36.0, 48.0, 60.0, 72.0, 82.0}) {
    ys.push_back(kDomeStartY + kDomeHeight * std::sin(deg * kPi / 180.0));
  }
  return ys;
}

bool isLip(const glm::dvec3& centroid) {
  if (centroid.z < 0.0) return false;
  const double u = centroid.x / 0.027, v = (centroid.y - kMouthY) / 0.0115;
  return u * u + v * v < 1.0;
}

}  // namespace

Status DefaultHeadOptions::validate() const {
  if (segments < 16 || segments > 128) {
    return Status::invalid("segments is " + std::to_string(segments) +
                           ", must be 16 to 128 (default 36)");
  }
  return Status::ok();
}

Character makeDefaultHead(const DefaultHeadOptions& options) {
  throwIfInvalid(options.validate(), "default head");
  Character character;
  character.name = "ilme_default_head";

  const std::array<glm::dvec3, kBoneCount> bone_pos = boneModelPositions();
  const std::vector<std::string>& names = defaultRigBones();
  for (int b = 0; b < kBoneCount; ++b) {
    Bone bone;
    bone.name = names[b];
    bone.parent = kParents[b];
    bone.rest_translation_m = bone.parent < 0 ? bone_pos[b] : bone_pos[b] - bone_pos[bone.parent];
    character.skeleton.bones.push_back(bone);
  }
  character.materials = {
      {"skin", {0.78, 0.66, 0.58, 1.0}, 0.75},     {"lips", {0.66, 0.36, 0.36, 1.0}, 0.6},
      {"eye_white", {0.92, 0.92, 0.90, 1.0}, 0.3}, {"iris", {0.10, 0.07, 0.05, 1.0}, 0.3},
      {"mouth", {0.22, 0.05, 0.06, 1.0}, 0.9},
  };

  Builder builder;
  const int segments = options.segments;
  const std::vector<double> heights = ringHeights();
  const int ring_count = static_cast<int>(heights.size());
  int mouth_ring = 0;
  for (int j = 0; j < ring_count; ++j) {
    if (heights[j] == kMouthY) mouth_ring = j;
  }
  std::vector<std::vector<std::uint32_t>> rings(ring_count);
  std::vector<std::uint32_t> mouth_lower(segments);  // the lower lip's copies of the mouth ring
  for (int j = 0; j < ring_count; ++j) {
    for (int k = 0; k < segments; ++k) {
      const double alpha = segmentAngle(k, segments);
      const glm::dvec3 p = surfaceAt(heights[j], alpha);
      const bool cut = j == mouth_ring && std::cos(alpha) > 0.0 && std::abs(p.x) < kMouthHalfWidth;
      rings[j].push_back(
          builder.add(p, skinWeights(p, cut ? LipSide::upper : LipSide::automatic, bone_pos)));
      if (j == mouth_ring) {
        mouth_lower[k] =
            cut ? builder.add(p, skinWeights(p, LipSide::lower, bone_pos)) : rings[j].back();
      }
    }
  }
  const Section top = sectionAt(kDomeStartY);
  const glm::dvec3 apex(0.0, kDomeStartY + kDomeHeight, top.cz);
  const std::uint32_t apex_index =
      builder.add(apex, skinWeights(apex, LipSide::automatic, bone_pos));

  const auto material_of = [&builder](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    const glm::dvec3 centroid =
        (builder.position(a) + builder.position(b) + builder.position(c)) / 3.0;
    return isLip(centroid) ? kLips : kSkin;
  };
  for (int j = 0; j + 1 < ring_count; ++j) {
    // Quads just below the mouth line use the lower lip's copies of its vertices.
    const std::vector<std::uint32_t>& lower_row = rings[j];
    const std::vector<std::uint32_t>& upper_row = j + 1 == mouth_ring ? mouth_lower : rings[j + 1];
    for (int k = 0; k < segments; ++k) {
      const int k1 = (k + 1) % segments;
      // Counter-clockwise seen from outside: along the ring toward +X, then up.
      const std::uint32_t a = lower_row[k], b = lower_row[k1], c = upper_row[k1], d = upper_row[k];
      builder.triangle(a, b, c, material_of(a, b, c));
      builder.triangle(a, c, d, material_of(a, c, d));
    }
  }
  for (int k = 0; k < segments; ++k) {
    const std::uint32_t a = rings[ring_count - 1][k], b = rings[ring_count - 1][(k + 1) % segments];
    builder.triangle(a, b, apex_index, kSkin);
  }

  // Eyeballs in the sockets, looking forward: a dark iris cap and the white.
  for (double side : {-1.0, 1.0}) {
    const double x = 0.032 * side, y = 0.204;
    const glm::dvec3 centre = faceSurface(x, y) + glm::dvec3(0.0, 0.0, -0.0035);
    const glm::dvec3 radii(0.0125);
    const auto head_only = [](const glm::dvec3&) { return single(kHead); };
    addEllipsoid(builder, centre, radii, {0.0, 0.25, 0.5}, 10, kIris, head_only);
    addEllipsoid(builder, centre, radii, {0.5, 1.2, 1.9, 2.6, kPi}, 10, kEyeWhite, head_only);
  }
  // The mouth cavity: hidden behind closed lips; its lower half follows the jaw.
  {
    const glm::dvec3 centre(0.0, kMouthY - 0.002, faceSurface(0.0, kMouthY).z - 0.045);
    const glm::dvec3 radii(0.030, 0.020, 0.030);
    std::vector<double> thetas;
    for (int i = 0; i <= 6; ++i) thetas.push_back(kPi * i / 6.0);
    addEllipsoid(builder, centre, radii, thetas, 8, kMouth, [](const glm::dvec3& p) {
      Weights w{};
      w[kJaw] = smoothstep(kMouthY + 0.004, kMouthY - 0.010, p.y);
      w[kHead] = 1.0 - w[kJaw];
      return w;
    });
  }

  character.parts = builder.parts(character.materials);
  if (options.arkit_morphs) addArkitMorphs(character);
  return character;
}

}  // namespace ilme::character
