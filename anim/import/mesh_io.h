#pragma once
// Import of a user's head (OBJ with usemtl parts, glTF 2.0) into a FaceModel: the
// file's units and axes are converted to the face frame (metres, +X subject's left,
// -Y out of the face, +Z up, origin midway between the eyeball centres), materials are
// mapped to surface parts, the mesh is split into cages by how they move (skin, rigid
// eyes, upper teeth, jaw-following lower teeth, tongue and gums), and the 21 landmarks
// are resolved from positions or vertex indices. Every bad input is an InputError that
// names the file and line (or the scene key) and what was expected.
#include <filesystem>
#include <string>
#include <vector>

#include "anim/rig/face_model.h"
#include "anim/rig/face_spec.h"
#include "anim/core/vec3.h"

namespace facefarm::anim {

// A polygon mesh as stored in the file: the file's units and axes, 0-based indices.
struct ImportedMesh {
  std::filesystem::path file;
  std::vector<Vec3> positions;          // file units
  std::vector<Vec3> normals;            // as read (unused by the rig: normals come from the limit surface)
  std::vector<float> uvs;               // 2 per UV value
  std::vector<int> face_sizes;          // vertices per face
  std::vector<int> face_indices;        // into positions, concatenated
  std::vector<int> face_uv_indices;     // into uvs/2, per face-vertex (empty = no UVs)
  std::vector<int> face_groups;         // per face, into group_names
  std::vector<std::string> group_names; // OBJ: usemtl name (or `g` name when there is no usemtl); glTF: material name
  std::vector<int> group_lines;         // OBJ line where the group first appears (0 for glTF)
  std::vector<int> face_lines;          // OBJ line of each face (0 for glTF), for messages
  // glTF only: index of each file vertex (all primitives concatenated, in order) in the
  // welded `positions` (glTF splits vertices at UV seams; the rig needs them joined).
  std::vector<int> file_vertex_to_welded;
  // glTF only: the meshes' morph targets (blendshapes), named by the mesh's
  // extras.targetNames (or "target<i>"), as position deltas per welded vertex in file
  // units with the node transform's linear part applied (zero where a target is silent).
  struct MorphTarget {
    std::string name;
    std::vector<Vec3> deltas;
  };
  std::vector<MorphTarget> morph_targets;
};

// OBJ: v, vt, vn, f (polygons; a, a/b, a//c, a/b/c; negative = relative), usemtl, g, o.
ImportedMesh read_obj(const std::filesystem::path& file);
// glTF 2.0 (.gltf or .glb): every triangle primitive of every mesh node of the default
// scene, with node transforms applied; vertices at identical positions are welded.
ImportedMesh read_gltf(const std::filesystem::path& file);
// The files a glTF head reads besides itself: each buffer's external uri (data: URIs and a
// .glb's own binary chunk excluded), resolved against the file's folder, percent-escapes
// decoded, in buffer order. What a manifest must hash to identify the head; empty for a
// file it cannot parse (the import reports that).
std::vector<std::filesystem::path> gltf_external_buffers(const std::filesystem::path& file);

// Faces the subdivider and the rig cannot take are bad input, named by their OBJ line
// (or glTF face index): a face of zero area (collinear or coincident corners) has no
// normal, and an edge shared by more than two faces (non-manifold) has no consistent
// Catmull-Clark neighbourhood. Throws InputError.
void check_face_geometry(const ImportedMesh& m);

// The rotation+scale from the file's axes to the face frame (no translation).
struct AxisConversion {
  Vec3 x_axis, y_axis, z_axis;  // face-frame X, Y, Z expressed in file coordinates
  double scale = 1;             // file units -> metres
  Vec3 apply(const Vec3& p) const { return Vec3{dot(p, x_axis), dot(p, y_axis), dot(p, z_axis)} * scale; }
};
// Throws InputError (at spec.where) when forward_axis is parallel to up_axis.
AxisConversion axis_conversion(const FaceSpec& spec);

// Reads spec.mesh_path (source "obj" or "gltf"), converts and rigs nothing yet: returns
// the cages (meshes[0] = skin) with landmarks, eye centres and reference length.
// Parts: spec.part_map maps file material names to parts; when it is empty every face is
// skin, otherwise a material without an entry is an InputError (so nothing is silently
// rendered with the wrong material).
FaceModel import_face(const FaceSpec& spec);

// Resolved landmarks of `spec` (scene keys override the sidecar file's), as vertex
// indices or file-unit positions; throws InputError naming the first missing bone.
struct LandmarkSource {
  std::array<int, kBoneCount> vertex{};     // -1 when given as a position
  std::array<Vec3, kBoneCount> position{};  // file units, when vertex < 0
  std::array<SourceLocation, kBoneCount> where{};
};
LandmarkSource read_landmarks(const FaceSpec& spec);

}  // namespace facefarm::anim
