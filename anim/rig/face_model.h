#pragma once
// A face before animation: control cages (Catmull-Clark) with parts, UVs and creases,
// the 21 landmarks, and how each cage moves. Built by the built-in head generator
// (head_builder) or by importing a user's mesh (mesh_io). Units: metres, face frame
// (+X subject's left, -Y out of the face, +Z up), origin between the eyes' centres.
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "anim/model/bones.h"
#include "anim/rig/frame_mesh.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

struct CageMesh {
  // Rigid: never moves; Jaw: follows the jaw bone as a whole; JawBlend: one piece that
  // spans the mouth (tongue and gums of an imported head) follows the jaw by a ramp in
  // height across the lip line (lower part with the jaw, upper part still).
  enum class Motion { Skinned, Rigid, Jaw, JawBlend };

  std::string name;                    // "skin", "eye.l", "teeth.upper", ...
  std::vector<Vec3> positions;         // metres
  std::vector<int> face_sizes;         // vertices per face (3, 4, or more)
  std::vector<int> face_indices;       // concatenated vertex indices, CCW from outside
  std::vector<SurfacePart> face_parts; // one per face
  std::vector<float> uvs;              // face-varying UV values, 2 per entry (may be empty)
  std::vector<int> face_uv_indices;    // one per face-vertex into uvs/2 (empty = no UVs)
  std::vector<std::pair<int, int>> crease_edges;  // vertex pairs
  std::vector<float> crease_sharpness;            // per crease edge, OpenSubdiv units
  // Named vertex index sets the builder knows (may be empty): the built-in head gives
  // "mouth.seam.upper"/"mouth.seam.lower" (the lip rows meeting at the seam, corner to
  // corner) and "eye.l.margin.upper"/"eye.l.margin.lower" (and eye.r), canthus to canthus.
  std::map<std::string, std::vector<int>> vertex_sets;
  // Imported heads only: each vertex's index in the file's vertex list (ImportedMesh::
  // positions, welded for glTF), so per-vertex data of the file (expression shapes,
  // morph targets) reaches the cage. Empty for the built-in head.
  std::vector<int> source_vertices;
  Motion motion = Motion::Skinned;
  bool subdivide = true;               // false: render the cage's triangles as they are

  std::size_t face_count() const { return face_sizes.size(); }
};

struct FaceModel {
  std::vector<CageMesh> meshes;              // meshes[0] is the skin
  std::array<Vec3, kBoneCount> landmarks{};  // metres, on the skin surface
  double reference_length_m = 0.063;         // 1 face unit: inter-pupillary distance
  Vec3 eye_centre_l, eye_centre_r;           // eyeball centres (autofocus, gaze)
};

}  // namespace facefarm::anim
