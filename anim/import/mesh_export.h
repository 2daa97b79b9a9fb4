#pragma once
// Writes a frame's face as Wavefront OBJ so a pose can be checked in Blender or
// MeshLab: one `o` per mesh, v / vt / vn, `usemtl <part>` per surface part, f. Metres,
// the face frame (+X subject's left, -Y out of the face, +Z up); importers with +Y up
// need "Z up" set on import (Blender: Forward -Y, Up Z).
#include <filesystem>
#include <vector>

#include "anim/model/animation_spec.h"
#include "anim/rig/face_model.h"
#include "anim/rig/face_spec.h"
#include "anim/rig/frame_mesh.h"

namespace facefarm::anim {

// Subdivided triangle meshes (FacePipeline::geometry_at). Throws std::runtime_error
// when the file cannot be written; writes to a temporary file, then renames.
void write_obj(const FrameGeometry& geometry, const std::filesystem::path& out);
// Control cages with their own polygons (FacePipeline::cage_at), area-weighted normals.
void write_obj(const std::vector<CageMesh>& cages, const std::filesystem::path& out);

// `facefarm mesh SCENE --frame F [--level L] --out FILE.obj`: the face at time
// `seconds` (= F / fps). level < 0: the scene's subdivision level; 0: the deformed
// cage; 1..4: the subdivided limit surface at that level.
void export_mesh_obj(const FaceSpec& face, const AnimationSpec& animation, double seconds, int level,
                     const std::filesystem::path& out);

}  // namespace facefarm::anim
