#pragma once
// The rig: 21 bones at the face's landmarks and their skin weights. Each bone pulls the
// skin with a smooth compact falloff w = (1 - (d/r)^2)^2 over the *geodesic* distance d
// on the skin cage (so influence follows the surface, not straight lines through the
// mouth or the eye), with the radius r per bone from anim/data/bone_radii.toml (face
// units). The geodesic search is barred from crossing the mouth seam and the eyelid
// openings; per vertex the weights are scaled so they sum to <= 1 and the remainder
// belongs to the static skull. Eyes are rigid, lower teeth follow the jaw.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "anim/bones.h"
#include "anim/face_model.h"

namespace facefarm::anim {

// Influence radius per bone, face units (1 = inter-pupillary distance).
struct BoneRadii {
  std::array<double, kBoneCount> radius{};
};
// Parses a bone-radii table ([radius] bone = number); `file` names it in errors.
BoneRadii parse_bone_radii(std::string_view text, const std::string& file);
// The built-in table (anim/data/bone_radii.toml, compiled in).
BoneRadii default_bone_radii();

// Height (Z, metres, face frame) of the lip line at lateral position x: a straight
// line from each mouth corner to the midpoint between lip.upper and lip.bottom.
double mouth_seam_height(const FaceModel& model, double x);

// Which side of a seam a skin vertex lies on, for the barriers (see rig.cpp).
enum class SeamSide : std::uint8_t { None = 0, UpperLip, LowerLip, UpperLid, LowerLid };
// Per vertex of `mesh`: the mouth band between the corners split by the lip line, and
// each eye's band split by the lid line; None outside the bands.
std::vector<SeamSide> classify_seam_sides(const FaceModel& model, const CageMesh& mesh);

// Undirected graph of a cage for shortest paths: the edges of every face plus the
// diagonals of its polygons (quads get both diagonals), lengths in metres.
struct MeshGraph {
  std::vector<int> offsets;     // CSR: neighbours of v are [offsets[v], offsets[v+1])
  std::vector<int> neighbours;
  std::vector<double> lengths;
  explicit MeshGraph(const CageMesh& mesh);
};

// Shortest-path distances (metres) from the surface point `source` over `graph`,
// seeded at the vertices of the faces around the vertex nearest to it (at their
// straight-line distance). Vertices with blocked[v] != 0 are never entered; distances
// beyond max_distance are left at +infinity.
std::vector<double> geodesic_distances(const CageMesh& mesh, const MeshGraph& graph, const Vec3& source,
                                       const std::vector<char>& blocked, double max_distance);

class Rig {
 public:
  Rig(const FaceModel& model, const BoneRadii& radii);

  // Weights of mesh m, vertex-major: weights(m)[v * kBoneCount + bone]. Skinned and
  // JawBlend meshes have them; Rigid and Jaw meshes have an empty vector.
  const std::vector<float>& weights(int mesh) const { return weights_[mesh]; }
  float weight(int mesh, int vertex, int bone) const {
    return weights_[mesh].empty() ? 0.f : weights_[mesh][vertex * kBoneCount + bone];
  }
  double radius_m(int bone) const { return radius_m_[bone]; }
  const std::vector<SeamSide>& seam_sides() const { return sides_; }  // of meshes[0]

 private:
  std::vector<std::vector<float>> weights_;
  std::array<double, kBoneCount> radius_m_{};
  std::vector<SeamSide> sides_;
};

}  // namespace facefarm::anim
