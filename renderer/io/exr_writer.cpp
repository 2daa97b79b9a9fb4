#include "renderer/io/exr_writer.h"

#include "anim/core/host_name.h"

#include <fcntl.h>
#include <cerrno>
#include <chrono>
#include <signal.h>
#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <Imath/half.h>

#include <cstring>
#include <stdexcept>

namespace facefarm {

namespace {

// An OpenEXR output stream into memory: the frame is encoded there, then written by one
// checked path (a short write must never be renamed into place).
class MemoryStream : public Imf::OStream {
 public:
  explicit MemoryStream(std::vector<unsigned char>* bytes) : Imf::OStream("memory"), bytes_(bytes) {}
  void write(const char c[], int n) override {
    if (position_ + n > bytes_->size()) bytes_->resize(position_ + n);
    std::memcpy(bytes_->data() + position_, c, static_cast<std::size_t>(n));
    position_ += static_cast<std::uint64_t>(n);
  }
  std::uint64_t tellp() override { return position_; }
  void seekp(std::uint64_t pos) override { position_ = pos; }

 private:
  std::vector<unsigned char>* bytes_;
  std::uint64_t position_ = 0;
};

Imf::Compression exr_compression(const std::string& name) {
  if (name == "none") return Imf::NO_COMPRESSION;
  if (name == "piz") return Imf::PIZ_COMPRESSION;
  if (name == "dwaa") return Imf::DWAA_COMPRESSION;
  if (name == "zip") return Imf::ZIP_COMPRESSION;
  throw std::runtime_error("unknown EXR compression '" + name + "' (expected zip, piz, dwaa or none)");
}

}  // namespace

bool is_colour_channel(const std::string& name) {
  return name == "R" || name == "G" || name == "B" || name == "A" || name.rfind("albedo.", 0) == 0;
}

void write_exr_atomic(const std::filesystem::path& final_path, const Image& image,
                      const ExrOptions& options) {
  std::vector<unsigned char> bytes;
  try {
    Imf::Header header(image.width, image.height);
    header.compression() = exr_compression(options.compression);
    for (const auto& [key, value] : options.metadata) header.insert(key, Imf::StringAttribute(value));
    // Half for colour only: data AOVs would lose depth precision (0.5 mm steps at
    // 0.7 m) and sample counts above 65504. OpenEXR does not convert float slices to
    // half channels on write, so half channels are rounded here (Imath's half(float),
    // round to nearest) into planes of their own.
    Imf::FrameBuffer fb;
    const std::size_t nc = image.channel_count(), pixels = static_cast<std::size_t>(image.width) * image.height;
    const std::size_t xs = nc * sizeof(float), ys = xs * static_cast<std::size_t>(image.width);
    char* base = reinterpret_cast<char*>(const_cast<float*>(image.data.data()));
    std::vector<std::vector<Imath::half>> half_planes;
    half_planes.reserve(nc);
    for (std::size_t c = 0; c < nc; ++c) {
      const std::string& name = image.channels[c];
      if (options.half && is_colour_channel(name)) {
        std::vector<Imath::half>& plane = half_planes.emplace_back(pixels);
        for (std::size_t p = 0; p < pixels; ++p) plane[p] = Imath::half(image.data[p * nc + c]);
        header.channels().insert(name, Imf::Channel(Imf::HALF));
        fb.insert(name, Imf::Slice(Imf::HALF, reinterpret_cast<char*>(plane.data()), sizeof(Imath::half),
                                   sizeof(Imath::half) * static_cast<std::size_t>(image.width)));
      } else {
        header.channels().insert(name, Imf::Channel(Imf::FLOAT));
        fb.insert(name, Imf::Slice(Imf::FLOAT, base + c * sizeof(float), xs, ys));
      }
    }
    MemoryStream memory(&bytes);
    Imf::OutputFile file(memory, header);
    file.setFrameBuffer(fb);
    file.writePixels(image.height);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write " + final_path.string() + ": " + e.what());
  }
  write_bytes_atomically(final_path, bytes.data(), bytes.size());
}

void remove_stale_temporaries(const std::filesystem::path& dir, const std::string& stem) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return;
  const std::string prefix = "." + stem + ".";
  const std::string here = this_host();
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    const auto writer = temporary_writer(name);
    if (name.rfind(prefix, 0) != 0 || !writer) continue;
    // Only temporaries of processes that are gone: a live farm task may share the folder.
    // Another host's process cannot be asked; a day without a write means it is gone.
    if (writer->host.empty() || writer->host == here) {
      const auto pid = static_cast<pid_t>(writer->pid);
      if (pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM)) continue;
    } else {
      const auto written = std::filesystem::last_write_time(entry.path(), ec);
      if (ec || std::filesystem::file_time_type::clock::now() - written < std::chrono::hours(24)) continue;
    }
    std::filesystem::remove_all(entry.path(), ec);  // a PNG-sequence temporary is a folder
  }
}

}  // namespace facefarm
