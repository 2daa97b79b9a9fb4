#pragma once
// Per-section parsers of the scene file; each reads its keys through a TomlReader
// (which rejects unknown keys in finish()) and fills its part of the SceneSpec.
#include "renderer/scene/scene_spec.h"
#include "renderer/scene/toml_reader.h"

namespace facefarm {

void parse_camera_section(TomlReader& r, CameraSpec& out);
void parse_light(TomlReader& r, LightSpec& out);
void parse_environment_section(TomlReader& r, EnvironmentSpec& out);
void parse_material(TomlReader& r, MaterialSpec& out);
void parse_render_section(TomlReader& r, RenderSpec& out);
void parse_output_section(TomlReader& r, OutputSpec& out);
void parse_sweep_section(TomlReader& r, SweepSpec& out);
void parse_face_section(TomlReader& r, anim::FaceSpec& out);            // face_section.cpp
void parse_animation_section(TomlReader& r, anim::AnimationSpec& out);  // animation_section.cpp
void parse_hair_section(TomlReader& r, anim::GroomSpec& out);            // hair_section.cpp

}  // namespace facefarm
