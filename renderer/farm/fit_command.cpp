#include "anim/core/atomic_file.h"
#include "renderer/farm/fit_command.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "anim/core/input_error.h"
#include "anim/fit/fit_output.h"
#include "anim/fit/normalise.h"
#include "anim/fit/tracks.h"
#include "anim/fit/trajectory_fit.h"
#include "anim/model/emotions.h"
#include "anim/model/facs.h"
#include "renderer/farm/trajectory_export.h"

namespace facefarm {

namespace fs = std::filesystem;

namespace {

// The format from the header when --format is not given.
std::string sniff_format(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError({file, 0, 0}, "", "cannot open the tracks file");
  std::string header;
  std::getline(in, header);
  if (header.rfind("time_s,", 0) == 0) return "facefarm";
  if (header.find("bone") != std::string::npos && header.find("time") != std::string::npos) return "bones";
  if (header.find("X_0") != std::string::npos) return "openface";
  throw InputError({file, 1, 1}, "header",
                   "cannot tell the format: expected an OpenFace CSV (X_0..), a bones CSV (time,bone,x,y,z) or a "
                   "facefarm trajectory CSV (time_s,...); or give --format");
}

std::optional<fit::Segment> parse_segment(const std::string& s) {
  if (s.empty()) return std::nullopt;
  double a = 0, b = 0;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%lf,%lf%c", &a, &b, &tail) != 2)
    throw InputError({}, "--segment", "expected T0,T1 in seconds (e.g. 0.25,1.25), got \"" + s + "\"");
  return fit::Segment{a, b, false};
}

void validate(const FitCommandOptions& o) {
  if (o.emotion.empty() || o.emotion.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-") != std::string::npos)
    throw InputError({}, "--emotion", "expected a name of letters, digits, _ or - (a table key), got \"" + o.emotion + "\"");
  if (o.emotion == "neutral") throw InputError({}, "--emotion", "neutral is the rest pose; name the fitted emotion");
  if (o.per != "bone" && o.per != "group")
    throw InputError({}, "--per", "expected bone or group, got \"" + o.per + "\"");
  if (!o.format.empty() && o.format != "openface" && o.format != "bones" && o.format != "facefarm")
    throw InputError({}, "--format", "expected openface, bones or facefarm, got \"" + o.format + "\"");
  if (fs::path(o.out).extension() != ".toml") throw InputError({}, "--out", "expected an emotion table file NAME.toml");
  if (!o.plot.empty() && fs::path(o.plot).extension() != ".png")
    throw InputError({}, "--plot", "expected a PNG file NAME.png (a PDF is written beside it)");
  if (!(o.min_confidence >= 0 && o.min_confidence <= 1))
    throw InputError({}, "--min-confidence", "expected a number in [0, 1]");
}

std::string text_of(const std::function<void(std::ostream&)>& emit) {
  std::ostringstream s;
  emit(s);
  return s.str();
}

}  // namespace

void run_fit_command(const FitCommandOptions& o, std::ostream& log) {
  validate(o);
  const std::string format = o.format.empty() ? sniff_format(o.tracks) : o.format;
  fit::NormaliseOptions norm;
  norm.segment = parse_segment(o.segment);
  norm.ipd = o.ipd;
  fit::FitProvenance from{o.tracks, format, 0, {}};
  fit::NormalisedTrack track;
  try {
    if (format == "openface") {
      const fit::LandmarkTrack t = fit::read_openface_csv(o.tracks, o.min_confidence);
      from.dropped = t.dropped;
      track = fit::normalise_landmarks(t, norm);
    } else {
      const fit::BoneTrack t = format == "bones" ? fit::read_bones_csv(o.tracks) : fit::read_facefarm_csv(o.tracks);
      from.dropped = t.dropped;
      track = fit::normalise_bones(t, norm);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    // Too few frames, no movement: a property of the recording, i.e. bad input.
    throw InputError({o.tracks, 0, 0}, "", e.what());
  }
  from.frames_used = static_cast<int>(track.time_s.size());
  const auto samples = fit::segment_samples(track.time_s, track.offsets, track.segment.t0, track.segment.t1);
  const fit::FitResult result =
      fit::fit_emotion(samples, o.per == "group" ? fit::FitScope::group : fit::FitScope::bone);

  // Everything is produced and checked before any file is written.
  const std::string table =
      text_of([&](std::ostream& s) { fit::write_emotion_table(s, o.emotion, result, track, from); });
  const std::string report = text_of([&](std::ostream& s) { fit::write_fit_report(s, result, track); });
  anim::EmotionTable::parse(table, o.out, anim::ActionUnitTable::builtin());  // the scene will load it
  if (!o.plot.empty()) {
    // The script reads the measured offsets and the report, and writes PNG + PDF.
    const fs::path plot(o.plot);
    const fs::path dir = plot.has_parent_path() ? plot.parent_path() : fs::path(".");
    fs::create_directories(dir);
    const std::string tag = fmt::format(".fit_{}", ::getpid());
    const fs::path measured = dir / (tag + "_measured.csv"), rep = dir / (tag + "_report.csv");
    write_file_atomically(measured, [&](std::ostream& s) { fit::write_measured_csv(s, track); });
    write_file_atomically(rep, [&](std::ostream& s) { s << report; });
    const std::string failed = run_python_script(
        "plot_fit.py", {"--measured", measured.string(), "--report", rep.string(), "--out", plot.string(),
                        "--title", fmt::format("{} fitted from {}", o.emotion, fs::path(o.tracks).filename().string())});
    fs::remove(measured);
    fs::remove(rep);
    if (!failed.empty()) throw std::runtime_error("the fit plot failed: " + failed + "; nothing written");
  }
  if (!o.report.empty()) write_file_atomically(o.report, [&](std::ostream& s) { s << report; });
  write_file_atomically(o.out, [&](std::ostream& s) { s << table; });

  int moving = 0;
  for (const auto& b : result.coord)
    for (const auto& c : b) moving += c.moving;
  log << fmt::format("fit {}: {} frames ({} dropped: success=0 {}, low confidence {}, NaN {}, incomplete {}); "
                     "segment {:.4f}..{:.4f} s ({}); {} of 63 coordinates move\n",
                     o.tracks, from.frames_used, from.dropped.total(), from.dropped.failed,
                     from.dropped.low_confidence, from.dropped.not_finite, from.dropped.incomplete,
                     track.segment.t0, track.segment.t1, track.segment.automatic ? "detected" : "given", moving);
  log << fmt::format("per {}: RMSE {:.4g} face units, R2 {:.4f}", o.per, result.rmse, result.r2);
  if (o.per == "group")
    log << fmt::format("; per bone: RMSE {:.4g}, R2 {:.4f} (group fit RMSE x{:.2f})", result.rmse_per_bone,
                       result.r2_per_bone, result.rmse / std::max(1e-300, result.rmse_per_bone));
  log << fmt::format("\nwrote {} (segment duration {:.4f} s)\n", o.out, track.segment.t1 - track.segment.t0);
}

CLI::App* add_fit_subcommand(CLI::App& app, FitCommandOptions& o) {
  auto* fit = app.add_subcommand("fit", "Fit the trajectory model (t_d, t_s, u) to recorded face tracks");
  fit->add_option("tracks", o.tracks, "OpenFace CSV, bones CSV or facefarm trajectory CSV")->required();
  fit->add_option("--emotion", o.emotion, "Name of the fitted emotion in the table")->required();
  fit->add_option("--format", o.format, "openface | bones | facefarm (default: from the header)");
  fit->add_option("--per", o.per, "bone (t_d, t_s per coordinate) | group (per Fig. 5 group)");
  fit->add_option("--segment", o.segment, "Onset-to-apex T0,T1 in seconds (default: detected)");
  fit->add_option("--out", o.out, "Emotion table to write (.toml)")->required();
  fit->add_option("--report", o.report, "Per-coordinate report CSV");
  fit->add_option("--plot", o.plot, "Measured-vs-fitted plot (.png, plus .pdf)");
  fit->add_option("--ipd", o.ipd, "bones CSV: inter-pupillary distance in the file's units (default 1)");
  fit->add_option("--min-confidence", o.min_confidence, "OpenFace rows below are dropped (default 0.8)");
  return fit;
}

}  // namespace facefarm
