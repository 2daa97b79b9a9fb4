// Frame ranges and chunking: the lists users type and the split farm tasks rely on.
#include <gtest/gtest.h>

#include <numeric>
#include <set>

#include "anim/core/input_error.h"
#include "renderer/farm/frame_range.h"

namespace facefarm {
namespace {

TEST(FrameRange, SingleAndRanges) {
  EXPECT_EQ(parse_frame_range("7"), (std::vector<int>{7}));
  EXPECT_EQ(parse_frame_range("1-5"), (std::vector<int>{1, 2, 3, 4, 5}));
  EXPECT_EQ(parse_frame_range("1-10x3"), (std::vector<int>{1, 4, 7, 10}));
  EXPECT_EQ(parse_frame_range("1-100x2").size(), 50u);
  EXPECT_EQ(parse_frame_range("1,5,10-12"), (std::vector<int>{1, 5, 10, 11, 12}));
  EXPECT_EQ(parse_frame_range("0-0"), (std::vector<int>{0}));
}

TEST(FrameRange, OverlapsAreMergedAndSorted) {
  EXPECT_EQ(parse_frame_range("5,1-3,2"), (std::vector<int>{1, 2, 3, 5}));
}

TEST(FrameRange, MalformedIsInputError) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "got an empty string"},
      {"a", "\"a\" does not start with a frame number"},
      {"5-", "\"5-\" has no end frame after '-'"},
      {"9-3", "\"9-3\" ends before it starts"},
      {"1-9x0", "\"1-9x0\" needs a step >= 1 after 'x'"},
      {"1-9y2", "unexpected \"y2\" in \"1-9y2\""},
      {"1,,2", "\"\" does not start with a frame number"},
      {"-3", "\"-3\" does not start with a frame number"},
      {"2147483647", "frame numbers go up to 9999999"},
      {"1-99999999x5", "frame numbers go up to 9999999"},
      {"99999999999", "\"99999999999\" does not start with a frame number"},
  };
  for (const auto& [text, why] : cases) {
    try {
      parse_frame_range(text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                "--frames: expected a frame range like 1-100, 1-100x2 or 1,5,10-20; " + why);
    }
  }
}

// Frames 0..last with frame f at f / fps and none after the end of the timeline.
TEST(FrameRange, LastTimelineFrame) {
  EXPECT_EQ(last_timeline_frame(2.5, 24), 60);
  EXPECT_EQ(last_timeline_frame(1.0, 4), 4);
  EXPECT_EQ(last_timeline_frame(1.125, 4), 4);   // 1.25 s would be past the end
  EXPECT_EQ(last_timeline_frame(0.1 * 3, 10), 3);  // 0.30000000000000004 * 10
  EXPECT_EQ(last_timeline_frame(0.0, 24), 0);
}

TEST(Chunk, Parse) {
  EXPECT_EQ(parse_chunk("3/10").index, 3);
  EXPECT_EQ(parse_chunk("3/10").count, 10);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0", "1/2x", "/2"}) {
    EXPECT_THROW(parse_chunk(bad), InputError) << bad;
  }
}

// Every frame lands in exactly one chunk, chunks are contiguous and balanced.
TEST(Chunk, EveryFrameInExactlyOneChunk) {
  for (int n : {0, 1, 7, 10, 100, 101}) {
    std::vector<int> frames(n);
    std::iota(frames.begin(), frames.end(), 1);
    for (int count : {1, 2, 3, 7, 16}) {
      std::vector<int> seen;
      std::size_t smallest = SIZE_MAX, largest = 0;
      for (int k = 1; k <= count; ++k) {
        const auto c = frames_of_chunk(frames, {k, count});
        smallest = std::min(smallest, c.size());
        largest = std::max(largest, c.size());
        for (std::size_t i = 1; i < c.size(); ++i) EXPECT_EQ(c[i], c[i - 1] + 1);  // contiguous
        seen.insert(seen.end(), c.begin(), c.end());
      }
      EXPECT_EQ(seen, frames) << n << " frames, " << count << " chunks";
      EXPECT_LE(largest - smallest, 1u);
    }
  }
}

}  // namespace
}  // namespace facefarm
