#pragma once
// `facefarm landmarks HEAD_SCENE --out landmarks.toml`: finds the 21 bone landmarks of
// an imported head automatically. The neutral head is rendered from the front and at
// ±30° yaw (with the P position AOV), an off-the-shelf 68-point detector
// (scripts/face-api/detect) finds the Multi-PIE landmarks in each image, each detected
// pixel is back-projected onto the mesh through the P AOV, the views are combined (per
// landmark the median over views), mapped to the 21 bones (anim/fit/landmark_map.h) and
// snapped to the nearest mesh vertex. Writes the landmarks file in the format of
// scenes/ict/landmarks.toml (vertex indices, file order) and reports how well the views
// agree, and, when the scene already has landmarks, how far the found ones are from them.
#include <array>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "anim/core/vec3.h"

namespace CLI {
class App;
}

namespace facefarm {

// One image's detection (scripts/face-api/detect): pixels, origin top-left.
struct DetectedFace {
  std::string file;
  int width = 0, height = 0;
  bool found = false;
  double score = 0;
  std::array<std::array<double, 2>, 68> landmarks{};
};

// Runs the detector on PNG files (one subprocess, argument vector, no shell). The
// detector is FACEFARM_FACE_DETECTOR or <source>/scripts/face-api/detect. Throws
// std::runtime_error when it cannot run or prints something unreadable.
std::vector<DetectedFace> detect_faces(const std::vector<std::filesystem::path>& pngs);

struct LandmarkFinderOptions {
  std::string scene;
  std::vector<std::string> sets;  // --set overrides
  std::string out;                // landmarks TOML
  std::string report;             // optional CSV: one row per bone
  std::string images;             // optional folder to keep the rendered views in
  int resolution = 400;           // square views, pixels
  int spp = 16;
  std::vector<double> yaw_deg = {0, -30, 30};
};

void run_landmark_finder(const LandmarkFinderOptions& options, std::ostream& log);

// Registers `landmarks` and its options on the command line, parsing into `options`.
CLI::App* add_landmarks_subcommand(CLI::App& app, LandmarkFinderOptions& options);

}  // namespace facefarm
