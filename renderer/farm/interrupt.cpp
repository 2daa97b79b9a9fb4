#include "renderer/farm/interrupt.h"

#include <fmt/format.h>

namespace facefarm {

namespace {

volatile std::sig_atomic_t g_pending_signal = 0;

extern "C" void record_signal(int signal) {
  if (g_pending_signal == 0) g_pending_signal = signal;
}

std::string signal_name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : fmt::format("signal {}", signal);
}

}  // namespace

InterruptGuard::InterruptGuard() {
  g_pending_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = record_signal;
  sigemptyset(&sa.sa_mask);
  // SA_RESTART: a write interrupted by the signal carries on (the frame being written
  // is completed, not torn); SA_RESETHAND: the second ^C kills at once.
  sa.sa_flags = SA_RESTART | SA_RESETHAND;
  sigaction(SIGINT, &sa, &previous_int_);
  sigaction(SIGTERM, &sa, &previous_term_);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int_, nullptr);
  sigaction(SIGTERM, &previous_term_, nullptr);
}

int pending_interrupt() { return g_pending_signal; }

Interrupted::Interrupted(int signal, int abandoned_frame, int frames_finished, int frames_total)
    : std::runtime_error(
          abandoned_frame >= 0
              ? fmt::format("interrupted by {}: frame {} abandoned (nothing of it written); {} of {} frame(s) "
                            "finished; run the same command again to resume",
                            signal_name(signal), abandoned_frame, frames_finished, frames_total)
              : fmt::format("interrupted by {} between frames: no frame abandoned; {} of {} frame(s) finished; "
                            "run the same command again to resume",
                            signal_name(signal), frames_finished, frames_total)),
      signal_(signal) {}

Interrupted::Interrupted(int signal, const std::string& what)
    : std::runtime_error(fmt::format("interrupted by {} {}", signal_name(signal), what)), signal_(signal) {}

void throw_if_interrupted(const std::string& what) {
  if (const int s = g_pending_signal) throw Interrupted(s, what);
}

void throw_if_interrupted(int frame, int frames_finished, int frames_total) {
  if (const int s = g_pending_signal) throw Interrupted(s, frame, frames_finished, frames_total);
}

}  // namespace facefarm
