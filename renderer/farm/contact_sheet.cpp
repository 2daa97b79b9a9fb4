#include "renderer/farm/contact_sheet.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "renderer/io/exr_writer.h"

namespace facefarm {

namespace fs = std::filesystem;

std::string label_font_path() {
  if (const char* env = std::getenv("FACEFARM_FONT"); env && *env) return env;
  const fs::path dejavu = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  if (!fs::exists(dejavu))
    throw std::runtime_error("font " + dejavu.string() +
                             " not found (labels need it): install Debian's package `fonts-dejavu-core`");
  return dejavu.string();
}

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) lines.push_back(l);
  return lines;
}

int text_width(const std::string& text, int font_px, const std::string& font) {
  int w = 0;
  for (const auto& line : lines_of(text)) {
    const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(line, font_px, font);
    if (r.defined()) w = std::max(w, r.width());
  }
  return w;
}

int line_height(int font_px) { return font_px * 3 / 2; }

}  // namespace

SheetGeometry sheet_geometry(const std::vector<SheetCell>& cells) {
  SheetGeometry g;
  for (const auto& c : cells) {
    if (c.image) {
      g.cell_w = std::max(g.cell_w, c.image->width);
      g.cell_h = std::max(g.cell_h, c.image->height);
    }
    g.label_lines = std::max(g.label_lines, static_cast<int>(lines_of(c.label).size()));
  }
  if (g.cell_w == 0) g.cell_w = g.cell_h = 64;
  // Readable at a glance: ~1/16 of the cell width, never below 11 px.
  g.font_px = std::clamp(g.cell_w / 16, 11, 28);
  const std::string font = label_font_path();
  for (const auto& c : cells) g.cell_w = std::max(g.cell_w, text_width(c.label, g.font_px, font) + g.font_px);
  return g;
}

DisplayFrame compose_sheet(const std::vector<SheetCell>& cells, const SheetLayout& layout, const SheetGeometry& g) {
  const std::string font = label_font_path();
  const int pad = std::max(4, g.font_px / 2);
  const int lh = line_height(g.font_px);
  const bool has_cols = std::any_of(layout.col_headers.begin(), layout.col_headers.end(), [](auto& s) { return !s.empty(); });
  const bool has_rows = std::any_of(layout.row_headers.begin(), layout.row_headers.end(), [](auto& s) { return !s.empty(); });
  int row_header_w = 0;
  if (has_rows)
    for (const auto& h : layout.row_headers) row_header_w = std::max(row_header_w, text_width(h, g.font_px, font) + 2 * pad);
  const int title_h = layout.title.empty() ? 0 : lh + pad;
  const int col_header_h = has_cols ? lh : 0;
  const int cell_total_w = g.cell_w + pad;
  const int cell_total_h = g.cell_h + g.label_lines * lh + pad;
  int width = std::max(row_header_w + layout.cols * cell_total_w + pad,
                       layout.title.empty() ? 0 : text_width(layout.title, g.font_px, font) + 2 * pad);
  int height = title_h + col_header_h + layout.rows * cell_total_h + pad;
  width += width % 2;  // even sizes suit every video codec
  height += height % 2;

  DisplayFrame out{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(width) * height * 3, 38)};
  // Images, centred in their cells.
  for (int r = 0; r < layout.rows; ++r) {
    for (int c = 0; c < layout.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * layout.cols + c;
      if (i >= cells.size() || !cells[i].image) continue;
      const DisplayFrame& im = *cells[i].image;
      const int x0 = row_header_w + pad + c * cell_total_w + (g.cell_w - im.width) / 2;
      const int y0 = title_h + col_header_h + pad + r * cell_total_h + (g.cell_h - im.height) / 2;
      for (int y = 0; y < im.height && y0 + y < height; ++y)
        std::copy_n(&im.rgb[static_cast<std::size_t>(y) * im.width * 3], std::min(im.width, width - x0) * 3,
                    &out.rgb[(static_cast<std::size_t>(y0 + y) * width + x0) * 3]);
    }
  }
  // Text on the same pixels, through an ImageBuf that wraps them.
  OIIO::ImageSpec spec(width, height, 3, OIIO::TypeDesc::UINT8);
  OIIO::ImageBuf buf(spec, out.rgb.data());
  const float white[3] = {1, 1, 1}, grey[3] = {0.75f, 0.75f, 0.75f};
  auto text = [&](int x, int y, const std::string& s, const float* colour, OIIO::ImageBufAlgo::TextAlignX ax) {
    if (s.empty()) return;
    // Baseline alignment one font size below y: labels line up whatever their letters.
    if (!OIIO::ImageBufAlgo::render_text(buf, x, y + g.font_px, s, g.font_px, font, {colour, 3}, ax,
                                         OIIO::ImageBufAlgo::TextAlignY::Baseline))
      throw std::runtime_error("cannot render label text with " + font + ": " + buf.geterror());
  };
  using AX = OIIO::ImageBufAlgo::TextAlignX;
  text(width / 2, pad / 2, layout.title, white, AX::Center);
  for (int c = 0; c < layout.cols && c < static_cast<int>(layout.col_headers.size()); ++c)
    text(row_header_w + pad + c * cell_total_w + g.cell_w / 2, title_h + pad / 2, layout.col_headers[c], grey, AX::Center);
  for (int r = 0; r < layout.rows && r < static_cast<int>(layout.row_headers.size()); ++r)
    text(pad, title_h + col_header_h + pad + r * cell_total_h + g.cell_h / 2 - lh / 2, layout.row_headers[r], grey, AX::Left);
  for (int r = 0; r < layout.rows; ++r) {
    for (int c = 0; c < layout.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * layout.cols + c;
      if (i >= cells.size()) continue;
      const std::vector<std::string> lines = lines_of(cells[i].label);
      for (std::size_t l = 0; l < lines.size(); ++l)
        text(row_header_w + pad + c * cell_total_w + g.cell_w / 2,
             title_h + col_header_h + pad + r * cell_total_h + g.cell_h + pad / 2 + static_cast<int>(l) * lh, lines[l],
             white, AX::Center);
    }
  }
  return out;
}

void write_display_png(const fs::path& path, const DisplayFrame& image) {
  const fs::path tmp = temporary_path_for(path);
  auto out = OIIO::ImageOutput::create("png");
  OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
  if (!out || !out->open(tmp.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, image.rgb.data()) ||
      !out->close()) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + ": " + (out ? out->geterror() : OIIO::geterror()));
  }
  fs::rename(tmp, path);
}

}  // namespace facefarm
