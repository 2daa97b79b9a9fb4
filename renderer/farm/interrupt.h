#pragma once
// SIGINT / SIGTERM during a render finish nothing half-way. The handler only records the
// signal (async-signal-safe); the render loop polls it once per tile and between the
// steps of a frame, and unwinds by throwing Interrupted, so destructors run, no
// temporary is left behind and the frames written before stay as they are.
#include <csignal>
#include <stdexcept>
#include <string>

namespace facefarm {

// Installs the handlers for its lifetime (restores the previous ones after). A second
// signal of the same kind takes the default action: a user can always insist.
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction previous_int_ {}, previous_term_ {};
};

// 0, or the number of the first SIGINT / SIGTERM received under an InterruptGuard.
int pending_interrupt();

// Thrown when a pending signal is seen. abandoned_frame: the frame given up (its
// partial image dropped, nothing of it written), or -1 when the signal came between frames.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, int abandoned_frame, int frames_finished, int frames_total);
  // Outside the frame loop: "interrupted by SIGINT <what>".
  Interrupted(int signal, const std::string& what);
  int signal() const { return signal_; }
  int exit_code() const { return 128 + signal_; }  // 130 for SIGINT, 143 for SIGTERM

 private:
  int signal_;
};

// Throws Interrupted if a signal is pending; `frame` is the frame in progress (-1: none).
void throw_if_interrupted(int frame, int frames_finished, int frames_total);
// The same for other work: `what` completes "interrupted by SIGTERM ...".
void throw_if_interrupted(const std::string& what);

}  // namespace facefarm
