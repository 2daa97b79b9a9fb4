#include "renderer/io/exr_reader.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <stdexcept>

namespace facefarm {

namespace {

std::vector<std::pair<std::string, std::string>> string_attributes(const Imf::Header& header) {
  std::vector<std::pair<std::string, std::string>> out;
  for (auto it = header.begin(); it != header.end(); ++it)
    if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) out.emplace_back(it.name(), s->value());
  return out;
}

}  // namespace

std::string ExrContents::string_attribute(const std::string& name) const {
  for (const auto& [k, v] : strings)
    if (k == name) return v;
  return "";
}

ExrContents read_exr_file(const std::filesystem::path& path, const std::vector<std::string>& wanted) {
  try {
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i dw = header.dataWindow();
    const int width = dw.max.x - dw.min.x + 1, height = dw.max.y - dw.min.y + 1;
    std::vector<std::string> names;
    if (wanted.empty()) {
      for (auto c = header.channels().begin(); c != header.channels().end(); ++c) names.emplace_back(c.name());
    } else {
      for (const std::string& w : wanted)
        if (header.channels().findChannel(w)) names.push_back(w);
    }
    ExrContents out{Image(width, height, names), string_attributes(header)};
    const std::size_t nc = names.size();
    if (nc > 0 && width > 0 && height > 0) {
      // Slices address pixel (x, y) of the data window at base + x·xs + y·ys.
      const std::size_t xs = nc * sizeof(float), ys = xs * static_cast<std::size_t>(width);
      char* origin = reinterpret_cast<char*>(out.image.data.data());
      const std::ptrdiff_t shift = -static_cast<std::ptrdiff_t>(dw.min.x) * static_cast<std::ptrdiff_t>(xs) -
                                   static_cast<std::ptrdiff_t>(dw.min.y) * static_cast<std::ptrdiff_t>(ys);
      Imf::FrameBuffer fb;
      for (std::size_t c = 0; c < nc; ++c)
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, origin + shift + c * sizeof(float), xs, ys));
      file.setFrameBuffer(fb);
      file.readPixels(dw.min.y, dw.max.y);
    }
    return out;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot read " + path.string() + ": " + e.what());
  }
}

std::string read_exr_string_attribute(const std::filesystem::path& path, const std::string& name) {
  try {
    Imf::InputFile file(path.c_str());
    const auto* a = file.header().findTypedAttribute<Imf::StringAttribute>(name);
    return a ? a->value() : "";
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace facefarm
