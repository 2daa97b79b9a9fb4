#include "renderer/core/progress.h"

#include <unistd.h>

#include <fmt/format.h>

namespace facefarm {

std::string format_duration(double s) {
  if (s < 60) return fmt::format("{:.1f}s", s);
  const long t = static_cast<long>(s + 0.5);
  if (t < 3600) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
}

ProgressReporter::ProgressReporter(int total_frames, std::FILE* out)
    : out_(out), tty_(::isatty(::fileno(out)) != 0), total_(total_frames),
      start_(std::chrono::steady_clock::now()) {}

void ProgressReporter::begin_frame(int ordinal, int frame_number) {
  std::lock_guard lock(mutex_);
  ordinal_ = ordinal;
  frame_ = frame_number;
  frame_start_ = std::chrono::steady_clock::now();
  if (tty_) draw(0, 1);
}

void ProgressReporter::tiles(int done, int total) {
  if (!tty_) return;
  std::lock_guard lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  draw(done, total);
}

void ProgressReporter::draw(int done_tiles, int total_tiles) {
  // ETA from the mean time of the frames rendered so far plus this frame's progress.
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frame_elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - frame_start_).count();
  const double frac = total_tiles > 0 ? double(done_tiles) / total_tiles : 0;
  std::string eta = "--";
  if (rendered_ > 0 || frac > 0.05) {
    const double per_frame = rendered_ > 0 ? rendered_seconds_ / rendered_ : frame_elapsed / frac;
    const double left = per_frame * (total_ - ordinal_) + per_frame * (1 - frac);
    eta = format_duration(left);
  }
  fmt::print(out_, "\r\033[Kframe {} ({}/{})  {:3.0f}%  elapsed {}  ETA {}", frame_, ordinal_,
             total_, 100 * frac, format_duration(elapsed), eta);
  std::fflush(out_);
}

void ProgressReporter::end_frame(double frame_seconds, const std::string& detail) {
  std::lock_guard lock(mutex_);
  ++rendered_;
  rendered_seconds_ += frame_seconds;
  if (tty_) fmt::print(out_, "\r\033[K");
  fmt::print(out_, "frame {} ({}/{}) done in {}{}{}\n", frame_, ordinal_, total_,
             format_duration(frame_seconds), detail.empty() ? "" : "  ", detail);
  std::fflush(out_);
}

void ProgressReporter::skipped(int frame_number, const std::string& why) {
  std::lock_guard lock(mutex_);
  fmt::print(out_, "frame {} skipped: {}\n", frame_number, why);
}

void ProgressReporter::finish() {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  fmt::print(out_, "{} frame(s) rendered, {} in total\n", rendered_, format_duration(elapsed));
}

}  // namespace facefarm
