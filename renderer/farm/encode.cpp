#include "renderer/farm/encode.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <regex>
#include <stdexcept>

#include <fmt/format.h>

#include "anim/core/input_error.h"
#include "renderer/farm/interrupt.h"
#include "renderer/farm/manifest.h"
#include "renderer/farm/subprocess.h"
#include "renderer/io/exr_reader.h"
#include "renderer/io/exr_writer.h"
#include "renderer/io/preview.h"

namespace facefarm {

namespace fs = std::filesystem;

DisplayFrame display_frame(const Image& linear, const ToneMapping& tone) {
  const Image display = tone_map_to_display(linear, tone);
  return DisplayFrame{display.width, display.height, to_rgb8(display)};
}

Image read_exr(const fs::path& exr, double* fps) {
  ExrContents contents = read_exr_file(exr, {"R", "G", "B", "A"});
  if (contents.image.channel_count() < 3 || contents.image.channel("R") != 0 || contents.image.channel("G") != 1 ||
      contents.image.channel("B") != 2)
    throw std::runtime_error(exr.string() + " has no R, G, B channels");
  if (fps) {
    *fps = 0;
    const std::string v = contents.string_attribute("facefarm:fps");
    if (!v.empty()) *fps = std::atof(v.c_str());
  }
  return std::move(contents.image);
}

DisplayFrame read_display_frame(const fs::path& exr, const ToneMapping& tone) {
  return display_frame(read_exr(exr), tone);
}

fs::path ffmpeg_executable() {
  const char* env = std::getenv("FACEFARM_FFMPEG");
  if (auto p = find_program(env && *env ? env : "ffmpeg")) return *p;
  throw std::runtime_error(
      "ffmpeg not found (videos need it): install Debian's package `ffmpeg` (sudo apt-get install ffmpeg)");
}

std::vector<fs::path> write_video(int count, const std::function<DisplayFrame(int)>& frame,
                                  const VideoOptions& options) {
  if (count <= 0) throw std::runtime_error("no frames to encode into " + options.mp4.string());
  if (!(options.fps > 0)) throw std::runtime_error("video frame rate must be > 0");
  const fs::path ffmpeg = ffmpeg_executable();
  const DisplayFrame first = frame(0);
  fs::create_directories(options.mp4.parent_path().empty() ? fs::path(".") : options.mp4.parent_path());

  // Final name -> temporary name, renamed only when ffmpeg succeeded.
  std::vector<std::pair<fs::path, fs::path>> outputs;
  auto temp = [&](const fs::path& final_path) {
    outputs.emplace_back(final_path, temporary_path_for(final_path));
    return outputs.back().second.string();
  };
  const std::string fps = fmt::format("{}", options.fps);
  std::vector<std::string> argv = {ffmpeg.string(), "-hide_banner", "-loglevel", "error", "-y",
                                   "-f", "rawvideo", "-pix_fmt", "rgb24",
                                   "-s", fmt::format("{}x{}", first.width, first.height),
                                   "-framerate", fps, "-i", "pipe:0"};
  // H.264 for players and slides: yuv420p needs even sizes, so pad by one black pixel.
  argv.insert(argv.end(), {"-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "medium",
                           "-crf", "18", "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4",
                           temp(options.mp4)});
  fs::path stem = options.mp4;
  stem.replace_extension();
  fs::path png_dir, png_tmp;
  if (options.lossless == "ffv1") {
    argv.insert(argv.end(), {"-c:v", "ffv1", "-level", "3", "-f", "matroska", temp(stem.string() + ".mkv")});
  } else if (options.lossless == "png") {
    png_dir = stem.string() + "_png";
    png_tmp = temporary_path_for(png_dir);
    fs::remove_all(png_tmp);
    fs::create_directories(png_tmp);
    argv.insert(argv.end(), {"-c:v", "png", "-start_number", "1", "-f", "image2", (png_tmp / "%04d.png").string()});
  } else if (!options.lossless.empty()) {
    throw std::runtime_error("unknown lossless format " + options.lossless);
  }
  if (options.preview == "webp") {
    argv.insert(argv.end(), {"-c:v", "libwebp_anim", "-quality", "80", "-loop", "0", "-f", "webp",
                             temp(stem.string() + ".webp")});
  } else if (options.preview == "gif") {
    // One palette for the whole clip, so the colours do not flicker between frames.
    argv.insert(argv.end(), {"-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse", "-loop", "0", "-f", "gif",
                             temp(stem.string() + ".gif")});
  } else if (!options.preview.empty()) {
    throw std::runtime_error("unknown preview format " + options.preview);
  }

  const fs::path log = temporary_path_for(stem.string() + ".ffmpeg.log");
  auto cleanup = [&] {
    std::error_code ec;
    for (const auto& [final_path, tmp] : outputs) fs::remove(tmp, ec);
    if (!png_tmp.empty()) fs::remove_all(png_tmp, ec);
    fs::remove(log, ec);
  };
  // Temporaries of encodes that were killed (their pid is gone): never renamed, only removed.
  const fs::path folder = options.mp4.parent_path().empty() ? fs::path(".") : options.mp4.parent_path();
  for (const std::string& s : {stem.filename().string(), stem.filename().string() + "_png"})
    remove_stale_temporaries(folder, s);

  // SIGINT/SIGTERM: ffmpeg is killed (it has its own process group, so a ^C reaches
  // only us), the temporaries go, and the caller reports one line and exits 130/143.
  const InterruptGuard interrupt_guard;
  const std::string interrupted = fmt::format("while encoding {}: nothing of it written; run the same command again",
                                              options.mp4.string());
  bool fed = true;
  int code = -1;
  try {
    PipedProcess ff(argv, log);
    try {
      for (int i = 0; i < count && fed; ++i) {
        throw_if_interrupted(interrupted);
        const DisplayFrame f = i == 0 ? first : frame(i);
        if (f.width != first.width || f.height != first.height)
          throw std::runtime_error(fmt::format("frame {} is {}x{}, the first is {}x{}", i, f.width, f.height,
                                               first.width, first.height));
        fed = ff.write(f.rgb.data(), f.rgb.size());
      }
      throw_if_interrupted(interrupted);
    } catch (...) {
      ff.kill();
      throw;
    }
    code = ff.finish();
    throw_if_interrupted(interrupted);  // during ffmpeg's last frames: nothing renamed yet
  } catch (...) {
    cleanup();
    throw;
  }
  if (code != 0 || !fed) {
    const std::string why = tail_of_file(log);
    cleanup();
    throw std::runtime_error(fmt::format("ffmpeg failed (exit {}) writing {}: {}", code, options.mp4.string(), why));
  }
  std::vector<fs::path> written;
  for (const auto& [final_path, tmp] : outputs) {
    fs::rename(tmp, final_path);
    written.push_back(final_path);
  }
  if (!png_dir.empty()) {
    // The old sequence is moved aside whole before the new one is renamed in: a kill
    // half-way through removing it would leave a folder with frames missing.
    const fs::path old = temporary_path_for(png_dir.string() + ".old");
    std::error_code ec;
    if (fs::exists(png_dir)) fs::rename(png_dir, old);
    fs::rename(png_tmp, png_dir);
    fs::remove_all(old, ec);
    written.push_back(png_dir);
  }
  std::error_code ec;
  fs::remove(log, ec);
  return written;
}

std::vector<ShotFrame> shot_frames(const fs::path& shot_dir) {
  static const std::regex name(R"(^([^.][^/]*)\.(\d+)\.exr$)");
  std::vector<ShotFrame> frames;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(shot_dir, ec)) {
    std::smatch m;
    const std::string file = e.path().filename().string();
    if (e.is_regular_file() && std::regex_match(file, m, name)) frames.push_back({std::stoi(m[2]), e.path()});
  }
  std::sort(frames.begin(), frames.end(), [](const ShotFrame& a, const ShotFrame& b) { return a.frame < b.frame; });
  return frames;
}

std::vector<fs::path> encode_shot(const fs::path& shot_dir, const EncodeOptions& options) {
  if (!fs::is_directory(shot_dir))
    throw InputError({}, "SHOT_DIR", "expected a shot folder with <name>.<frame>.exr files, \"" +
                                         shot_dir.string() + "\" is not a folder");
  const std::vector<ShotFrame> frames = shot_frames(shot_dir);
  if (frames.empty())
    throw InputError({}, "SHOT_DIR", "expected <name>.<frame>.exr files in \"" + shot_dir.string() + "\", found none");
  if (options.fps < 0 || options.fps > 1000) throw InputError({}, "--fps", "expected 0 < fps <= 1000");
  if (!options.lossless.empty() && options.lossless != "png" && options.lossless != "ffv1")
    throw InputError({}, "--lossless", "expected png or ffv1, got \"" + options.lossless + "\"");
  if (!options.preview.empty() && options.preview != "webp" && options.preview != "gif")
    throw InputError({}, "--preview", "expected webp or gif, got \"" + options.preview + "\"");
  if (!options.out.empty() && options.out.extension() != ".mp4")
    throw InputError({}, "--out", "expected a file name ending in .mp4, got \"" + options.out.string() + "\"");

  double fps = options.fps;
  if (fps == 0) {
    read_exr(frames.front().exr, &fps);
    if (!(fps > 0)) fps = 24;
  }
  // The shot's own preview look (exposure and curve from its manifest), unless overridden.
  ManifestOutput look;
  if (fs::exists(manifest_path(shot_dir))) look = manifest_output(read_manifest(manifest_path(shot_dir)));
  ToneMapping tone{options.exposure.value_or(look.preview_exposure.value_or(0.0)), ToneCurve::Filmic};
  if (look.tone_map) parse_tone_curve(*look.tone_map, &tone.curve);
  VideoOptions v;
  v.fps = fps;
  const fs::path canonical = fs::weakly_canonical(shot_dir);
  v.mp4 = options.out.empty() ? canonical / (canonical.filename().string() + ".mp4") : options.out;
  v.lossless = options.lossless;
  v.preview = options.preview;
  return write_video(static_cast<int>(frames.size()),
                     [&](int i) { return read_display_frame(frames[i].exr, tone); }, v);
}

}  // namespace facefarm
