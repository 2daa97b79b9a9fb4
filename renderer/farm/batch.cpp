#include "renderer/farm/batch.h"

#include <algorithm>
#include <sstream>

#include <fmt/format.h>

#include "anim/core/input_error.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {

const std::vector<std::string>& basic_emotions() {
  static const std::vector<std::string> six = {"joy", "sadness", "surprise", "fear", "anger", "disgust"};
  return six;
}

namespace {

// Segments that move to an emotion other than neutral: the ones a batch re-targets.
std::vector<std::size_t> emotion_segments(const SceneSpec& scene) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < scene.animation.timeline.size(); ++i) {
    const auto& seg = scene.animation.timeline[i];
    if (seg.kind != "emotion") continue;
    if (std::any_of(seg.target.begin(), seg.target.end(),
                    [](const auto& c) { return !c.emotion.empty() && c.emotion != "neutral"; }))
      out.push_back(i);
  }
  return out;
}

std::vector<std::string> parse_emotion_list(const std::string& text) {
  if (text == "all") return basic_emotions();
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string e; std::getline(s, e, ',');) {
    if (e.empty() || e.front() == '.' || e.find_first_of("/\\ \"") != std::string::npos)
      throw InputError({}, "--emotions", "expected all or emotion names separated by commas (joy,fear), got \"" + text + "\"");
    if (std::find(out.begin(), out.end(), e) != out.end())
      throw InputError({}, "--emotions", "\"" + e + "\" is listed twice");
    out.push_back(e);
  }
  if (out.empty()) throw InputError({}, "--emotions", "expected all or emotion names separated by commas");
  return out;
}

}  // namespace

ShotJob plan_batch(const std::filesystem::path& scene_file, const std::vector<std::string>& sets,
                   const std::string& emotions, const std::string& command_line) {
  const SceneSpec base = load_scene(scene_file, sets);
  const std::vector<std::size_t> segments = emotion_segments(base);
  if (segments.empty())
    throw InputError({scene_file.string(), 0, 0}, "animation.timeline",
                     "a batch needs at least one segment moving to an emotion (to = \"joy\"), whose emotion it replaces");
  ShotJob job;
  job.kind = "batch";
  job.dir = job_folder(base);
  job.title = fmt::format("{}: batch of {}", base.output.shot, scene_file.filename().string());
  job.command_line = command_line;
  job.neutral_cell = true;
  const std::vector<std::string> names = parse_emotion_list(emotions);
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::vector<std::string> extra;
    for (std::size_t seg : segments) extra.push_back(string_override(fmt::format("animation.timeline[{}].to", seg), names[i]));
    JobShot shot;
    shot.name = names[i];
    shot.label = names[i];
    shot.params = {{"emotion", names[i]}};
    try {
      shot.scene = load_shot_scene(scene_file, sets, extra, job.dir, names[i]);
    } catch (const InputError& e) {
      // The scene was fine before the emotion went in: the emotion is what is wrong.
      throw InputError({}, "--emotions", "\"" + names[i] + "\" cannot be rendered: " + e.what());
    }
    job.shots.push_back(std::move(shot));
  }
  // Sheet: neutral first, then the emotions, at most 4 a row (4x2 for all six).
  const int cells = static_cast<int>(names.size()) + 1;
  job.layout.cols = std::min(cells, 4);
  job.layout.rows = (cells + job.layout.cols - 1) / job.layout.cols;
  job.layout.title = job.title;
  for (std::size_t i = 0; i < job.shots.size(); ++i) {
    job.shots[i].row = static_cast<int>(i + 1) / job.layout.cols;
    job.shots[i].col = static_cast<int>(i + 1) % job.layout.cols;
  }
  job.video_cols = std::min<int>(3, static_cast<int>(names.size()));  // 3x2 for all six
  return job;
}

}  // namespace facefarm
