#include "renderer/farm/contact_sheet.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cmath>
#include <memory>

#include "renderer/io/png_writer.h"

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

// UTF-8 to code points (a malformed byte stands for itself).
std::vector<char32_t> code_points(const std::string& s) {
  std::vector<char32_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (n < 0 || i + n >= s.size() + (n == 0)) {
      out.push_back(c);
      ++i;
      continue;
    }
    char32_t cp = n == 0 ? c : c & (0x3f >> n);
    bool ok = true;
    for (int k = 1; k <= n; ++k) {
      const unsigned char d = static_cast<unsigned char>(s[i + k]);
      ok = ok && (d >> 6) == 2;
      cp = (cp << 6) | (d & 0x3f);
    }
    out.push_back(ok ? cp : c);
    i += ok ? n + 1 : 1;
  }
  return out;
}

// Labels set with FreeType at a pixel size: glyphs rendered anti-aliased (8-bit
// coverage), laid out by their advances on a common baseline.
class LabelFont {
 public:
  LabelFont(const std::string& font, int px) {
    if (FT_Init_FreeType(&library_)) throw std::runtime_error("FreeType cannot start");
    if (FT_New_Face(library_, font.c_str(), 0, &face_) || FT_Set_Pixel_Sizes(face_, 0, static_cast<FT_UInt>(px))) {
      FT_Done_FreeType(library_);
      throw std::runtime_error("cannot load the label font " + font);
    }
  }
  ~LabelFont() {
    FT_Done_Face(face_);
    FT_Done_FreeType(library_);
  }
  LabelFont(const LabelFont&) = delete;
  LabelFont& operator=(const LabelFont&) = delete;

  // Calls glyph(pen x, slot) for each rendered glyph of `text`, pen starting at 0.
  template <class F>
  void layout(const std::string& text, F&& glyph) {
    int pen = 0;
    for (char32_t cp : code_points(text)) {
      if (FT_Load_Char(face_, cp, FT_LOAD_RENDER)) continue;
      glyph(pen, face_->glyph);
      pen += static_cast<int>(face_->glyph->advance.x >> 6);
    }
  }
  // Horizontal extent [begin, end) of the inked pixels relative to the pen origin.
  std::pair<int, int> extent(const std::string& text) {
    int lo = 0, hi = 0;
    bool any = false;
    layout(text, [&](int pen, FT_GlyphSlot g) {
      if (g->bitmap.width == 0) return;
      const int a = pen + g->bitmap_left, b = a + static_cast<int>(g->bitmap.width);
      lo = any ? std::min(lo, a) : a;
      hi = any ? std::max(hi, b) : b;
      any = true;
    });
    return {lo, hi};
  }

 private:
  FT_Library library_ = nullptr;
  FT_Face face_ = nullptr;
};

int text_width(const std::string& text, int font_px, const std::string& font) {
  LabelFont f(font, font_px);
  int w = 0;
  for (const auto& line : lines_of(text)) {
    const auto [lo, hi] = f.extent(line);
    w = std::max(w, hi - lo);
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
  // Text over the same pixels: colour blended by the glyph's coverage.
  LabelFont label_font(font, g.font_px);
  const float white[3] = {1, 1, 1}, grey[3] = {0.75f, 0.75f, 0.75f};
  enum class AX { Left, Center };
  auto text = [&](int x, int y, const std::string& s, const float* colour, AX ax) {
    if (s.empty()) return;
    // Baseline one font size below y: labels line up whatever their letters.
    const int baseline = y + g.font_px;
    if (ax == AX::Center) {
      const auto [lo, hi] = label_font.extent(s);
      x -= lo + (hi - lo) / 2;
    }
    label_font.layout(s, [&](int pen, FT_GlyphSlot glyph) {
      const FT_Bitmap& bm = glyph->bitmap;
      const int gx = x + pen + glyph->bitmap_left, gy = baseline - glyph->bitmap_top;
      for (int r = 0; r < static_cast<int>(bm.rows); ++r) {
        const int py = gy + r;
        if (py < 0 || py >= height) continue;
        for (int c = 0; c < static_cast<int>(bm.width); ++c) {
          const int px = gx + c;
          if (px < 0 || px >= width) continue;
          const float a = bm.buffer[r * bm.pitch + c] / 255.0f;
          if (a <= 0) continue;
          std::uint8_t* dst = &out.rgb[(static_cast<std::size_t>(py) * width + px) * 3];
          for (int k = 0; k < 3; ++k)
            dst[k] = static_cast<std::uint8_t>(std::lround(std::clamp(dst[k] / 255.0f * (1 - a) + colour[k] * a, 0.0f, 1.0f) * 255.0f));
        }
      }
    });
  };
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
  write_png_rgb8_atomic(path, image.width, image.height, image.rgb.data());
}

}  // namespace facefarm
