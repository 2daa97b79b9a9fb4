#pragma once
// A float image with named channels, interleaved, row-major, top row first.
// Channel names follow the EXR convention: "R","G","B","A","albedo.R","N.X","Z",...
#include <cstddef>
#include <string>
#include <vector>

namespace facefarm {

struct Image {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  std::vector<float> data;  // width * height * channels.size()

  Image() = default;
  Image(int w, int h, std::vector<std::string> names)
      : width(w), height(h), channels(std::move(names)),
        data(static_cast<std::size_t>(w) * h * channels.size(), 0.0f) {}

  std::size_t channel_count() const { return channels.size(); }
  // Index of a channel by name, or -1.
  int channel(const std::string& name) const {
    for (std::size_t i = 0; i < channels.size(); ++i)
      if (channels[i] == name) return static_cast<int>(i);
    return -1;
  }
  float& at(int x, int y, int c) {
    return data[(static_cast<std::size_t>(y) * width + x) * channels.size() + c];
  }
  float at(int x, int y, int c) const {
    return data[(static_cast<std::size_t>(y) * width + x) * channels.size() + c];
  }
};

}  // namespace facefarm
