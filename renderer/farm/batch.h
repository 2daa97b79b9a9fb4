#pragma once
// `facefarm batch`: one scene rendered once per emotion — its emotion segments set to
// that emotion — into <output.directory>/<output.shot>/<emotion>/, then the videos,
// trajectory plots, a labelled contact sheet of the apexes (neutral + each emotion), a
// grid video and the report (renderer/farm/shot_job.h).
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/farm/shot_job.h"

namespace facefarm {

// The six basic emotions of the paper, in the order the batch renders them.
const std::vector<std::string>& basic_emotions();

// Plans the batch (every shot's scene loaded and validated; nothing written).
// emotions: "all" or a comma-separated list. Throws InputError (field "--emotions", or the
// scene's "animation.timeline" when it has no segment moving to an emotion).
ShotJob plan_batch(const std::filesystem::path& scene_file, const std::vector<std::string>& sets,
                   const std::string& emotions, const std::string& command_line);

}  // namespace facefarm
