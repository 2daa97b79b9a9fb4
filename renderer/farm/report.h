#pragma once
// The job folder's index.html: one self-contained page (relative links only, no
// network, no script) that shows a batch, a sweep or one rendered shot (its index.html
// then sits in the shot folder) — the grid video and every shot's
// video as HTML5 <video>, the contact sheet, the trajectory plots — and a table of each
// shot's parameters and frame status (from its manifest.json when there is one, else
// from the frames on disk).
#include <string>

namespace facefarm {

struct ShotJob;
struct ShotJobOptions;

// Writes <job.dir>/index.html atomically.
void write_job_report(const ShotJob& job, const ShotJobOptions& options);

// Escapes text for HTML element content and attribute values.
std::string html_escape(const std::string& text);

}  // namespace facefarm
