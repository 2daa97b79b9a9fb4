#pragma once
// Videos from frames: H.264 MP4 (libx264, yuv420p, CRF 18, +faststart), optional
// lossless copies (FFV1 in Matroska, or a PNG sequence) and animated previews
// (WebP, GIF), all by Debian's ffmpeg run from an argument vector with the frames
// piped to it as raw 8-bit sRGB. Every output is written under a temporary name and
// renamed when ffmpeg has succeeded.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "renderer/core/image.h"

namespace facefarm {

// A display-referred frame: 8-bit sRGB RGB, row-major, top row first.
struct DisplayFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3
};

// A linear render tone-mapped with the PNG preview's curve (renderer/io/preview.h).
DisplayFrame display_frame(const Image& linear, double exposure_stops);
// Reads an EXR (R, G, B) and tone-maps it. Throws std::runtime_error.
DisplayFrame read_display_frame(const std::filesystem::path& exr, double exposure_stops);
// Reads a linear EXR's RGB(A) channels; fps is set from facefarm:fps metadata (0 if absent).
Image read_exr(const std::filesystem::path& exr, double* fps = nullptr);

struct VideoOptions {
  double fps = 24;                 // frames per second, > 0
  std::filesystem::path mp4;       // the H.264 output
  std::string lossless;            // "" | "ffv1" (<stem>.mkv) | "png" (<stem>_png/0001.png ...)
  std::string preview;             // "" | "webp" | "gif" (<stem>.webp / .gif, looping)
};

// Encodes frame(0) .. frame(count - 1) (all the same size); returns the files written.
// Throws std::runtime_error if ffmpeg is missing (naming the Debian package) or fails.
std::vector<std::filesystem::path> write_video(int count, const std::function<DisplayFrame(int)>& frame,
                                               const VideoOptions& options);

// The EXR frames of a shot folder (`<name>.<frame>.exr`, not hidden), by frame number.
struct ShotFrame {
  int frame = 0;
  std::filesystem::path exr;
};
std::vector<ShotFrame> shot_frames(const std::filesystem::path& shot_dir);

// `facefarm encode`: tone-maps a shot folder's EXR sequence into a video.
struct EncodeOptions {
  double fps = 0;                       // 0 = the frames' facefarm:fps metadata, else 24
  std::optional<double> exposure;       // stops; default: the manifest's output.preview_exposure, else 0
  std::filesystem::path out;            // "" = <shot>/<shot name>.mp4
  std::string lossless, preview;        // as VideoOptions
};
// Throws InputError (field "SHOT_DIR", "--fps", ...) for bad input, runtime_error otherwise.
std::vector<std::filesystem::path> encode_shot(const std::filesystem::path& shot_dir, const EncodeOptions& options);

// The ffmpeg executable (FACEFARM_FFMPEG, else `ffmpeg` on PATH); throws
// std::runtime_error naming the Debian package when there is none.
std::filesystem::path ffmpeg_executable();

}  // namespace facefarm
