#include "renderer/scene/sections.h"

namespace facefarm {

// [hair]: eyebrows, eyelashes and (scalp = true) short scalp hair grown on the skin
// (anim/head/hair_groom.h, scalp_groom.h). Their materials are [materials.eyebrow],
// [materials.eyelash] and [materials.scalp_hair] (type = "hair").
void parse_hair_section(TomlReader& r, anim::GroomSpec& h) {
  h.enabled = r.boolean("enabled", h.enabled);
  h.brows = r.boolean("brows", h.brows);
  h.lashes = r.boolean("lashes", h.lashes);
  h.brow_density_per_cm2 = r.number("brow_density", h.brow_density_per_cm2, 0, 400, "hairs per cm²");
  h.brow_length_mm = r.number("brow_length", h.brow_length_mm, 1, 30, "mm");
  h.brow_thickness_mm = r.number("brow_thickness", h.brow_thickness_mm, 0.01, 0.3, "mm");
  h.lash_count = static_cast<int>(r.integer("lash_count", h.lash_count, 0, 400));
  h.lash_length_mm = r.number("lash_length", h.lash_length_mm, 1, 30, "mm");
  h.lash_thickness_mm = r.number("lash_thickness", h.lash_thickness_mm, 0.01, 0.3, "mm");
  h.scalp = r.boolean("scalp", h.scalp);
  h.scalp_density_per_cm2 = r.number("scalp_density", h.scalp_density_per_cm2, 1, 400, "strands per cm²");
  h.scalp_length_mm = r.number("scalp_length", h.scalp_length_mm, 3, 60, "mm");
  h.scalp_thickness_mm = r.number("scalp_thickness", h.scalp_thickness_mm, 0.02, 0.5, "mm");
  h.scalp_widows_peak_mm = r.number("scalp_widows_peak", h.scalp_widows_peak_mm, 0, 15, "mm");
  h.scalp_clump_radius_mm = r.number("scalp_clump_radius", h.scalp_clump_radius_mm, 0, 10, "mm");
  h.scalp_clump_tightness = r.number("scalp_clump_tightness", h.scalp_clump_tightness, 0, 1, "");
  const std::string was = h.scalp_parting > 0 ? "left" : h.scalp_parting < 0 ? "right" : "none";
  const std::string parting = r.choice("scalp_parting", was, {"none", "left", "right"});
  h.scalp_parting = parting == "left" ? 1 : parting == "right" ? -1 : 0;
  h.seed = static_cast<std::uint64_t>(r.integer("seed", static_cast<std::int64_t>(h.seed), 0, 1ll << 52));
  r.finish();
}

}  // namespace facefarm
