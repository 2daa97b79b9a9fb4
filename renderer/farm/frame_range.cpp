#include "renderer/farm/frame_range.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <set>

#include "anim/core/input_error.h"

namespace facefarm {

namespace {

// Frame numbers are written with at least four digits; beyond this a typo is likelier.
constexpr int kMaxFrame = 9'999'999;

// Reads a non-negative integer at the front of `s`, advancing it; false if none.
bool read_int(std::string_view& s, int* out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, *out);
  if (ec != std::errc() || p == s.data() || *out < 0) return false;
  s.remove_prefix(p - s.data());
  return true;
}

}  // namespace

std::vector<int> parse_frame_range(const std::string& text, const std::string& field) {
  auto bad = [&](const std::string& why) {
    throw InputError({}, field, "expected a frame range like 1-100, 1-100x2 or 1,5,10-20; " + why);
  };
  if (text.empty()) bad("got an empty string");
  std::set<int> frames;
  std::string_view rest(text);
  while (true) {
    const std::size_t comma = rest.find(',');
    std::string_view item = rest.substr(0, comma);
    const std::string item_text(item);
    int first = 0, last = 0, step = 1;
    if (!read_int(item, &first)) bad("\"" + item_text + "\" does not start with a frame number");
    last = first;
    if (!item.empty() && item.front() == '-') {
      item.remove_prefix(1);
      if (!read_int(item, &last)) bad("\"" + item_text + "\" has no end frame after '-'");
      if (last < first) bad("\"" + item_text + "\" ends before it starts");
      if (!item.empty() && item.front() == 'x') {
        item.remove_prefix(1);
        if (!read_int(item, &step) || step < 1) bad("\"" + item_text + "\" needs a step >= 1 after 'x'");
      }
    }
    if (!item.empty()) bad("unexpected \"" + std::string(item) + "\" in \"" + item_text + "\"");
    if (last > kMaxFrame) bad("frame numbers go up to " + std::to_string(kMaxFrame));
    for (long f = first; f <= last; f += step) frames.insert(static_cast<int>(f));
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return {frames.begin(), frames.end()};
}

ChunkSpec parse_chunk(const std::string& text) {
  ChunkSpec c;
  std::string_view s(text);
  const bool ok = read_int(s, &c.index) && !s.empty() && s.front() == '/' &&
                  (s.remove_prefix(1), read_int(s, &c.count)) && s.empty();
  if (!ok || c.count < 1 || c.index < 1 || c.index > c.count)
    throw InputError({}, "--chunk", "expected K/N with 1 <= K <= N (e.g. 3/10), got \"" + text + "\"");
  return c;
}

int last_timeline_frame(double duration_s, double fps) {
  return static_cast<int>(std::floor(duration_s * fps + 1e-9));
}

std::vector<int> frames_of_chunk(const std::vector<int>& frames, ChunkSpec chunk) {
  // Chunk k covers [k*n/N, (k+1)*n/N): contiguous, sizes differ by at most one.
  const std::size_t n = frames.size();
  const std::size_t k = static_cast<std::size_t>(chunk.index - 1);
  const std::size_t begin = k * n / chunk.count, end = (k + 1) * n / chunk.count;
  return {frames.begin() + begin, frames.begin() + end};
}

}  // namespace facefarm
