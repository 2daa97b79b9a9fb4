#include "renderer/io/exr_writer.h"

#include <fcntl.h>
#include <cerrno>
#include <signal.h>
#include <unistd.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <stdexcept>

namespace facefarm {

namespace OIIO_NS = OIIO;

bool is_colour_channel(const std::string& name) {
  return name == "R" || name == "G" || name == "B" || name == "A" || name.rfind("albedo.", 0) == 0;
}

void write_exr_atomic(const std::filesystem::path& final_path, const Image& image,
                      const ExrOptions& options) {
  auto fail = [&](const std::string& why) {
    throw std::runtime_error("cannot write " + final_path.string() + ": " + why);
  };
  auto out = OIIO_NS::ImageOutput::create("openexr");
  if (!out) fail("OpenImageIO has no OpenEXR writer: " + OIIO_NS::geterror());

  OIIO_NS::ImageSpec spec(image.width, image.height, static_cast<int>(image.channel_count()),
                          options.half ? OIIO_NS::TypeDesc::HALF : OIIO_NS::TypeDesc::FLOAT);
  spec.channelnames = image.channels;
  if (options.half) {
    // Half for colour only: data AOVs would lose depth precision (0.5 mm steps at
    // 0.7 m) and sample counts above 65504.
    spec.channelformats.clear();
    for (const std::string& name : image.channels)
      spec.channelformats.push_back(is_colour_channel(name) ? OIIO_NS::TypeDesc::HALF : OIIO_NS::TypeDesc::FLOAT);
  }
  spec.alpha_channel = image.channel("A");
  spec.z_channel = image.channel("Z");
  spec.attribute("compression", options.compression);
  for (const auto& [key, value] : options.metadata) spec.attribute(key, value);

  // Encoded in memory, then written by one checked path: OpenImageIO's own file output
  // does not report short writes, and would rename a truncated frame into place.
  std::vector<unsigned char> bytes;
  OIIO_NS::Filesystem::IOVecOutput memory(bytes);
  if (!out->set_ioproxy(&memory)) fail("the OpenEXR writer cannot write to memory");
  if (!out->open(final_path.string(), spec)) fail(out->geterror());
  if (!out->write_image(OIIO_NS::TypeDesc::FLOAT, image.data.data())) fail(out->geterror());
  if (!out->close()) fail(out->geterror());
  write_bytes_atomically(final_path, bytes.data(), bytes.size());
}

void remove_stale_temporaries(const std::filesystem::path& dir, const std::string& stem) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  const std::string prefix = "." + stem + ".";
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.find(".tmp-") == std::string::npos) continue;
    // Only temporaries of processes that are gone: a live farm task may share the folder.
    const std::string pid_text = name.substr(name.rfind('-') + 1);
    const pid_t pid = static_cast<pid_t>(std::atol(pid_text.c_str()));
    if (pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM)) continue;
    std::filesystem::remove_all(entry.path(), ec);  // a PNG-sequence temporary is a folder
  }
}

}  // namespace facefarm
