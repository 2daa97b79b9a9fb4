#include "anim/rig/frame_mesh.h"

#include <array>

namespace facefarm::anim {

namespace {
constexpr std::array<std::string_view, static_cast<int>(SurfacePart::Count)> kPartNames = {
    "skin", "lips", "sclera", "iris", "pupil", "cornea", "mouth", "teeth", "other", "garment",
    "eyebrow", "eyelash", "scalp_hair"};
}

std::string_view surface_part_name(SurfacePart part) {
  return kPartNames.at(static_cast<int>(part));
}

std::vector<std::string> surface_part_names() { return {kPartNames.begin(), kPartNames.end()}; }

bool parse_surface_part(std::string_view name, SurfacePart* out) {
  for (std::size_t i = 0; i < kPartNames.size(); ++i) {
    if (kPartNames[i] == name) {
      *out = static_cast<SurfacePart>(i);
      return true;
    }
  }
  return false;
}

}  // namespace facefarm::anim
