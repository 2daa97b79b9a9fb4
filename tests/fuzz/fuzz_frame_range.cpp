// Fuzzes the frame-range and chunk parsers: line 1 is a range, line 2 a chunk K/N.
// Ranges with 6+ digit numbers are skipped: valid, but millions of frames only slow the fuzzer.
#include <algorithm>
#include <cstdint>
#include <string>

#include "anim/core/input_error.h"
#include "renderer/farm/frame_range.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nl = input.find('\n');
  const std::string range = input.substr(0, nl), chunk = nl == std::string::npos ? "1/1" : input.substr(nl + 1);
  int run = 0;
  for (char c : range) {
    run = (c >= '0' && c <= '9') ? run + 1 : 0;
    if (run >= 6) return 0;
  }
  try {
    const auto frames = facefarm::parse_frame_range(range, "--frames");
    const auto c = facefarm::parse_chunk(chunk);
    const auto part = facefarm::frames_of_chunk(frames, c);
    // A chunk is a part of the sorted range (render_job refuses an empty one).
    if (!std::includes(frames.begin(), frames.end(), part.begin(), part.end())) __builtin_trap();
  } catch (const facefarm::InputError&) {
  }
  return 0;
}
