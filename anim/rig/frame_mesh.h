#pragma once
// The contract between anim/ and renderer/: the triangle meshes of one frame.
// Space: world = the face frame in metres (+X subject's left, -Y out of the face,
// +Z up). Topology is fixed for a shot; only positions and normals change per frame.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace facefarm::anim {

struct WrinkleField;  // anim/rig/wrinkles.h

// Which material a triangle gets; scenes map these names to materials.
enum class SurfacePart : std::uint8_t {
  Skin = 0,
  Lips,
  Sclera,
  Iris,
  Pupil,
  Cornea,
  MouthInterior,
  Teeth,
  Other,
  Garment,  // the built-in bust's top, which hides where the neck ends
  Eyebrow,   // hair strands (CurveSet), not triangles
  Eyelash,
  ScalpHair,  // short scalp hair strands (hair.scalp)
  Count
};

std::string_view surface_part_name(SurfacePart part);
// Parses "skin", "lips", "sclera", ...; false when the name is unknown.
bool parse_surface_part(std::string_view name, SurfacePart* out);
// Every part's name, in SurfacePart order (for validating scene keys).
std::vector<std::string> surface_part_names();

struct FrameMesh {
  std::string name;                 // "head", "eye.l", ...
  std::vector<float> positions;     // xyz per vertex, metres, world space
  std::vector<float> normals;       // xyz per vertex, unit length, outward
  std::vector<float> uvs;           // uv per vertex (may be empty)
  std::vector<std::uint32_t> triangles;  // 3 vertex indices per triangle, CCW from outside
  std::vector<SurfacePart> parts;   // one per triangle
  // Optional linear RGB per vertex; when present the renderer uses it as the diffuse
  // albedo (debug views such as the bone-weight display).
  std::vector<float> vertex_colours;
  // Optional linear-RGB multiplier per vertex of the material's albedo (painted brows and
  // lid margins of the skin; see anim/rig/skin_tint.h). Empty = 1.
  std::vector<float> albedo_scale;
  // Optional xyz per vertex, metres: where the vertex sits on the rest-pose surface (face
  // frame). Procedural surface detail (pores) is evaluated there, so it moves with the
  // skin instead of sliding over it. Empty = the positions themselves.
  std::vector<float> reference_positions;
  // Optional fine wrinkles (anim/rig/wrinkles.h), shading detail evaluated at the
  // reference positions minus `wrinkle_origin` (the face frame's origin in the world,
  // metres): the shot's shared height field and this frame's activation per wrinkle.
  std::shared_ptr<const WrinkleField> wrinkles;
  std::vector<float> wrinkle_activation;
  float wrinkle_origin[3] = {0, 0, 0};
  bool deforming = true;            // false: positions are the same in every frame

  std::size_t vertex_count() const { return positions.size() / 3; }
  std::size_t triangle_count() const { return triangles.size() / 3; }
};

// Hair strands of one frame: cubic Bézier curves, one segment of 4 control points per
// strand (root first, on the skin), each point x y z (metres, world) and radius (metres).
struct CurveSet {
  std::string name;                 // "eyebrows", "eyelashes", "scalp hair"
  SurfacePart part = SurfacePart::Eyebrow;
  std::vector<float> points;        // 16 floats per strand
  bool deforming = true;

  std::size_t strand_count() const { return points.size() / 16; }
};

struct FrameGeometry {
  std::vector<FrameMesh> meshes;
  std::vector<CurveSet> curves;     // empty unless the scene grows hair ([hair])
};

}  // namespace facefarm::anim
