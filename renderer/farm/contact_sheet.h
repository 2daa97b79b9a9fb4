#pragma once
// Labelled grids of frames: the contact sheet of a batch or sweep (PNG) and each frame
// of its grid video. Text is set with FreeType in DejaVu
// Sans (Debian's fonts-dejavu-core), never with hand-drawn glyphs.
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/farm/encode.h"

namespace facefarm {

// One cell of the grid: an image (nullptr = an empty cell, e.g. a point not sampled or
// a shot not rendered yet) and the text printed under it (lines separated by '\n').
struct SheetCell {
  const DisplayFrame* image = nullptr;
  std::string label;
};

struct SheetLayout {
  int cols = 1, rows = 1;
  std::string title;                     // printed above the grid ("" = none)
  std::vector<std::string> col_headers;  // one per column above it ("" = none)
  std::vector<std::string> row_headers;  // one per row left of it ("" = none)
};

// Pixel geometry of a sheet, fixed once so every frame of a grid video has one size.
struct SheetGeometry {
  int cell_w = 0, cell_h = 0;  // image area of a cell, pixels
  int font_px = 12;            // label size, pixels
  int label_lines = 1;         // lines under each cell
};
// Cells as large as the largest image; the font scales with the cell and the cell grows
// so the widest label fits.
SheetGeometry sheet_geometry(const std::vector<SheetCell>& cells);

// The grid, row-major cells (rows * cols of them), on a dark grey background with white
// text. Throws std::runtime_error if the font is missing (naming fonts-dejavu-core).
DisplayFrame compose_sheet(const std::vector<SheetCell>& cells, const SheetLayout& layout,
                           const SheetGeometry& geometry);

// 8-bit sRGB PNG, written atomically.
void write_display_png(const std::filesystem::path& path, const DisplayFrame& image);

// DejaVu Sans (FACEFARM_FONT overrides); throws naming the Debian package when absent.
std::string label_font_path();

}  // namespace facefarm
