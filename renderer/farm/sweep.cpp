#include "renderer/farm/sweep.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <fmt/format.h>

#include "anim/core/input_error.h"
#include "renderer/farm/trajectory_export.h"
#include "renderer/scene/scene_parser.h"

namespace facefarm {

std::vector<std::string> split_sweep_values(const std::string& text) {
  std::vector<std::string> out;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    } else if (c == ',' && depth == 0) {
      out.push_back(cur);
      cur.clear();
      continue;
    }
    cur += c;
  }
  out.push_back(cur);
  return out;
}

std::string safe_name(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == '"' || c == '\'' || c == ' ') continue;
    out += std::isalnum(c) || c == '.' || c == '+' || c == '-' ? static_cast<char>(c) : '_';
  }
  return out.empty() ? "_" : out;
}

namespace {

// The last component of a key path ("animation.timeline[0].alpha" -> "alpha"); the whole
// key where two axes would share it.
std::vector<std::string> short_keys(const std::vector<SweepAxisSpec>& axes) {
  auto last = [](const std::string& k) {
    const auto dot = k.rfind('.');
    return dot == std::string::npos ? k : k.substr(dot + 1);
  };
  std::vector<std::string> out;
  for (const auto& a : axes) {
    const int same = static_cast<int>(std::count_if(axes.begin(), axes.end(), [&](auto& b) { return last(b.key) == last(a.key); }));
    out.push_back(same > 1 ? a.key : last(a.key));
  }
  return out;
}

// A value as printed on the sheet: TOML strings without their quotes.
std::string display_value(const std::string& v) {
  if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front()) return v.substr(1, v.size() - 2);
  return v;
}

std::vector<SweepAxisSpec> parse_vary(const std::vector<std::string>& vary) {
  std::vector<SweepAxisSpec> axes;
  for (const auto& v : vary) {
    const auto eq = v.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == v.size())
      throw InputError({}, "--vary", "expected KEY=V1,V2,... (e.g. animation.timeline[0].alpha=0.5,1), got \"" + v + "\"");
    SweepAxisSpec a;
    a.key = v.substr(0, eq);
    a.values = split_sweep_values(v.substr(eq + 1));
    for (const auto& value : a.values)
      if (value.empty()) throw InputError({}, "--vary", "empty value in \"" + v + "\"");
    axes.push_back(a);
  }
  return axes;
}

}  // namespace

ShotJob plan_sweep(const std::filesystem::path& scene_file, const std::vector<std::string>& sets,
                   const SweepRequest& request, const std::string& command_line) {
  const SceneSpec base = load_scene(scene_file, sets);
  const std::vector<SweepAxisSpec> axes = request.vary.empty() ? base.sweep.vary : parse_vary(request.vary);
  if (axes.empty())
    throw InputError({}, "--vary", "a sweep needs at least one --vary KEY=V1,V2,... (or [[sweep.vary]] in the scene)");
  std::set<std::string> seen;
  for (const auto& a : axes) {
    if (a.key.rfind("output.directory", 0) == 0 || a.key.rfind("output.shot", 0) == 0 || a.key.rfind("sweep", 0) == 0)
      throw InputError({}, "--vary", "\"" + a.key + "\" cannot be swept: the sweep sets it for every point");
    if (!seen.insert(a.key).second) throw InputError({}, "--vary", "\"" + a.key + "\" is varied twice");
  }
  const int sample = request.sample >= 0 ? request.sample : base.sweep.sample;
  const int frame = request.frame >= -1 ? request.frame : base.sweep.frame;
  std::vector<std::string> bones = !request.bones.empty() ? request.bones : base.sweep.bones;
  if (bones.empty()) bones = {"lip.corner.l", "brow.inner.l"};
  resolve_trajectory_bones({bones, 0});  // unknown names fail as --bones

  // Every point of the grid, axis 0 slowest; then the sample, evenly spaced in that order.
  std::size_t total = 1;
  for (const auto& a : axes) total *= a.values.size();
  if (total > 10000) throw InputError({}, "--vary", fmt::format("the grid has {} points; at most 10000", total));
  std::vector<std::size_t> points;
  if (sample <= 0 || static_cast<std::size_t>(sample) >= total) {
    for (std::size_t i = 0; i < total; ++i) points.push_back(i);
  } else {
    for (int i = 0; i < sample; ++i) points.push_back(static_cast<std::size_t>(std::floor((i + 0.5) * total / sample)));
  }

  ShotJob job;
  job.kind = "sweep";
  job.dir = job_folder(base);
  job.command_line = command_line;
  job.sheet_frame = frame;
  job.overlay_bones = bones;
  const std::vector<std::string> keys = short_keys(axes);
  std::string varied;
  for (std::size_t a = 0; a < axes.size(); ++a) varied += (a ? " x " : "") + keys[a];
  job.title = fmt::format("{}: sweep of {} over {}", base.output.shot, scene_file.filename().string(), varied);
  // Rows by the first axis, columns by the others (one row when there is one axis).
  std::size_t rest = total / axes[0].values.size();
  job.layout.title = job.title;
  job.layout.rows = axes.size() == 1 ? 1 : static_cast<int>(axes[0].values.size());
  job.layout.cols = axes.size() == 1 ? static_cast<int>(axes[0].values.size()) : static_cast<int>(rest);
  if (axes.size() > 1) {
    for (const auto& v : axes[0].values) job.layout.row_headers.push_back(keys[0] + " = " + display_value(v));
    for (std::size_t c = 0; c < rest; ++c) {
      std::string header;
      std::size_t k = c;
      for (std::size_t a = axes.size(); a-- > 1;) {
        const std::size_t n = axes[a].values.size();
        header = keys[a] + " = " + display_value(axes[a].values[k % n]) + (header.empty() ? "" : ", " + header);
        k /= n;
      }
      job.layout.col_headers.push_back(header);
    }
  }

  std::set<std::string> names;
  for (std::size_t p : points) {
    JobShot shot;
    std::vector<std::string> extra;
    std::size_t k = p;
    std::vector<std::size_t> index(axes.size());
    for (std::size_t a = axes.size(); a-- > 0;) {
      index[a] = k % axes[a].values.size();
      k /= axes[a].values.size();
    }
    for (std::size_t a = 0; a < axes.size(); ++a) {
      const std::string& value = axes[a].values[index[a]];
      extra.push_back(axes[a].key + "=" + value);
      shot.name += (a ? "_" : "") + safe_name(keys[a]) + "-" + safe_name(value);
      shot.label += (a ? "\n" : "") + keys[a] + " = " + display_value(value);
      shot.params.emplace_back(axes[a].key, display_value(value));
    }
    for (int n = 2; !names.insert(shot.name).second; ++n) shot.name += "_" + std::to_string(n);
    shot.row = axes.size() == 1 ? 0 : static_cast<int>(index[0]);
    shot.col = axes.size() == 1 ? static_cast<int>(index[0]) : static_cast<int>(p % rest);
    try {
      shot.scene = load_shot_scene(scene_file, sets, extra, job.dir, shot.name);
    } catch (const InputError& e) {
      throw InputError({}, "--vary", "point " + shot.name + ": " + e.what());
    }
    job.shots.push_back(std::move(shot));
  }
  return job;
}

}  // namespace facefarm
