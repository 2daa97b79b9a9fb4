#pragma once
// Progress on stderr: on a terminal one self-updating line (frame i/N, tiles, elapsed,
// ETA); otherwise (logs, farm tasks) exactly one line per finished frame.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace facefarm {

class ProgressReporter {
 public:
  ProgressReporter(int total_frames, std::FILE* out = stderr);

  void begin_frame(int ordinal, int frame_number);   // ordinal: 1..total
  void tiles(int done, int total);                    // from the render loop
  void end_frame(double frame_seconds, const std::string& detail);
  void skipped(int frame_number, const std::string& why);
  void finish();

  bool interactive() const { return tty_; }

 private:
  void draw(int done_tiles, int total_tiles);

  std::FILE* out_;
  bool tty_;
  int total_;
  int ordinal_ = 0, frame_ = 0, rendered_ = 0;
  double rendered_seconds_ = 0;
  std::chrono::steady_clock::time_point start_, frame_start_, last_draw_;
  std::mutex mutex_;
};

// "1h02m", "3m05s", "12.3s".
std::string format_duration(double seconds);

}  // namespace facefarm
