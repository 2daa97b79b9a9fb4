#pragma once
// `facefarm info`: a validated summary of a scene (frames, duration, bones, mesh sizes,
// output paths, a cost estimate), built without rendering anything.
#include <ostream>

#include "renderer/farm/render_job.h"

namespace facefarm {

void print_scene_info(const SceneSpec& scene, const RenderJobOptions& options, std::ostream& out);

}  // namespace facefarm
