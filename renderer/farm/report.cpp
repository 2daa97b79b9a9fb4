#include "renderer/farm/report.h"

#include <algorithm>
#include <ctime>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "renderer/farm/encode.h"
#include "renderer/farm/status.h"
#include "renderer/farm/shot_job.h"
#include "renderer/io/exr_reader.h"
#include "renderer/io/exr_writer.h"

namespace facefarm {

namespace fs = std::filesystem;

std::string html_escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

// A link relative to the job folder, each path component percent-encoded.
std::string href(const fs::path& relative) {
  std::string out;
  for (const auto& part : relative) {
    if (!out.empty()) out += '/';
    for (unsigned char c : part.string()) {
      if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') out += static_cast<char>(c);
      else out += fmt::format("%{:02X}", c);
    }
  }
  return out;
}

double exr_render_seconds(const fs::path& exr) {
  return std::atof(read_exr_string_attribute(exr, "facefarm:render_seconds").c_str());
}

// A shot's frame counts against the frames the job asks for, as `facefarm status` sees
// them (EXRs on disk, live claims, the manifest's failures and timings).
struct ShotCounts {
  int expected = 0, done = 0, failed = 0, rendering = 0;
  double render_seconds = 0;  // the manifest's timings, else the frames' own headers
  bool manifest = false;
  int missing() const { return expected - done - failed - rendering; }
};

ShotCounts shot_counts(const JobShot& s, const ShotJobOptions& options) {
  RenderJobOptions all = options.render;
  all.chunk.clear();  // the report is about the whole shot, whichever chunk ran
  const std::vector<int> frames = job_frames(s.scene, all);
  const fs::path dir = s.scene.output.directory / s.scene.output.shot;
  const ShotStatus st = shot_status(dir);
  ShotCounts c;
  c.manifest = st.has_manifest;
  c.expected = static_cast<int>(frames.size());
  auto count = [&](const std::vector<int>& list) {
    return static_cast<int>(std::count_if(list.begin(), list.end(), [&](int f) {
      return std::binary_search(frames.begin(), frames.end(), f);
    }));
  };
  c.done = count(st.done);
  c.failed = count(st.failed);
  c.rendering = count(st.rendering);
  c.render_seconds = st.render_seconds;
  if (!st.has_manifest)
    for (int f : st.done)
      if (std::binary_search(frames.begin(), frames.end(), f)) c.render_seconds += exr_render_seconds(frame_path(s.scene, f));
  return c;
}

std::string figure_img(const fs::path& dir, const fs::path& rel, const std::string& alt, const std::string& cls) {
  if (!fs::exists(dir / rel)) return "";
  return fmt::format("<img class=\"{}\" src=\"{}\" alt=\"{}\">", cls, href(rel), html_escape(alt));
}

std::string figure_video(const fs::path& dir, const fs::path& rel, const std::string& cls) {
  if (!fs::exists(dir / rel)) return "";
  return fmt::format("<video class=\"{}\" src=\"{}\" controls loop muted autoplay playsinline preload=\"auto\"></video>",
                     cls, href(rel));
}

}  // namespace

void write_job_report(const ShotJob& job, const ShotJobOptions& options) {
  std::ostringstream h;
  const std::string title = html_escape(job.title);
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<title>" << title << "</title>\n"
    << "<style>\n"
       "body{font-family:'DejaVu Sans',sans-serif;background:#1e1e1e;color:#ddd;margin:1.5em;}\n"
       "h1,h2{font-weight:normal;} a{color:#9cf;}\n"
       "table{border-collapse:collapse;margin:1em 0;} td,th{border:1px solid #444;padding:3px 8px;text-align:left;}\n"
       "th{background:#2a2a2a;} td.ok{color:#8d8;} td.bad{color:#f88;}\n"
       ".wide{max-width:100%;} .shots{display:flex;flex-wrap:wrap;gap:1em;}\n"
       ".shot{background:#262626;padding:0.6em;} .shot video{max-width:320px;display:block;}\n"
       ".shot img{max-width:480px;display:block;margin-top:0.4em;} code{color:#ccc;}\n"
       "</style>\n</head>\n<body>\n";
  h << "<h1>" << title << "</h1>\n";
  if (!job.command_line.empty()) h << "<p><code>" << html_escape(job.command_line) << "</code></p>\n";

  const std::string grid = figure_video(job.dir, "grid.mp4", "wide");
  if (!grid.empty()) h << "<h2>Grid video</h2>\n" << grid << "\n";
  const std::string sheet = figure_img(job.dir, "contact_sheet.png", "contact sheet", "wide");
  if (!sheet.empty()) h << "<h2>Contact sheet</h2>\n" << sheet << "\n";
  const std::string overlay = figure_img(job.dir, "trajectories_overlay.png", "trajectories of every point", "wide");
  if (!overlay.empty()) h << "<h2>Trajectories of every point</h2>\n" << overlay << "\n";

  // The table: one row per shot, its parameters, then its frame status.
  std::vector<std::string> keys;
  for (const auto& s : job.shots)
    for (const auto& [k, v] : s.params)
      if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  h << "<h2>Shots</h2>\n<table>\n<tr><th>shot</th>";
  for (const auto& k : keys) h << "<th>" << html_escape(k) << "</th>";
  h << "<th>spp</th><th>resolution</th><th>frames done</th><th>missing</th><th>failed</th>"
       "<th>render time [s]</th><th>status from</th></tr>\n";
  for (const auto& s : job.shots) {
    const ShotCounts st = shot_counts(s, options);
    h << "<tr><td><a href=\"#" << html_escape(s.name) << "\">" << html_escape(s.name) << "</a></td>";
    for (const auto& k : keys) {
      std::string value;
      for (const auto& [pk, pv] : s.params)
        if (pk == k) value = pv;
      h << "<td>" << html_escape(value) << "</td>";
    }
    h << "<td>" << s.scene.render.spp << "</td><td>" << s.scene.render.width << "&times;" << s.scene.render.height
      << "</td><td class=\"" << (st.done == st.expected ? "ok" : "bad") << "\">" << st.done << " / " << st.expected
      << "</td><td>" << st.missing() << "</td><td>" << st.failed << "</td><td>"
      << (st.render_seconds > 0 ? fmt::format("{:.1f}", st.render_seconds) : std::string("&ndash;")) << "</td><td>"
      << (st.manifest ? "manifest.json" : "files on disk") << "</td></tr>\n";
  }
  h << "</table>\n";

  h << "<h2>Each shot</h2>\n<div class=\"shots\">\n";
  for (const auto& s : job.shots) {
    // The shot's folder relative to the job's: its name, or none when the shot is the job.
    fs::path rel = fs::path(s.scene.output.directory / s.scene.output.shot).lexically_relative(job.dir);
    if (rel == ".") rel.clear();
    h << "<div class=\"shot\" id=\"" << html_escape(s.name) << "\"><div>" << html_escape(s.label) << "</div>\n";
    h << figure_video(job.dir, rel / (s.name + ".mp4"), "") << "\n";
    h << figure_img(job.dir, rel / "trajectory.png", "trajectories of " + s.name, "") << "\n";
    if (fs::exists(job.dir / rel / "trajectory.csv"))
      h << "<a href=\"" << href(rel / "trajectory.csv") << "\">trajectory.csv</a>\n";
    h << "</div>\n";
  }
  h << "</div>\n";
  const std::time_t now = std::time(nullptr);
  char when[64];
  std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&now));
  h << "<p>Written by facefarm " << FACEFARM_VERSION << " at " << when << ".</p>\n</body>\n</html>\n";

  const fs::path path = job.dir / "index.html";
  const fs::path tmp = temporary_path_for(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    out << h.str();
    if (!out) throw std::runtime_error("cannot write " + path.string());
  }
  fs::rename(tmp, path);
}

}  // namespace facefarm
