#pragma once
// A font atlas for the overlay, rasterised at start-up with OpenCV's Hershey simplex font (so no
// font data is embedded or installed): ASCII 32..126 in one row of cells, coverage in [0, 255].

#include <array>
#include <cstdint>
#include <vector>

namespace ctr::render {

struct TextAtlas {
  struct Glyph {
    int x = 0, width = 0;  ///< cell in the atlas [px]
    int advance = 0;       ///< pen advance [px]
  };
  int width = 0, height = 0;         ///< atlas size; every cell is `height` tall
  std::vector<std::uint8_t> pixels;  ///< width * height coverage, rows top first
  std::array<Glyph, 95> glyphs{};    ///< ASCII 32..126
  int solid_x = 0;                   ///< a fully covered 4x4 block at (solid_x, 0): boxes
  int pad = 0;                       ///< empty border of every cell [px]
};

/// Rasterises the atlas with the given OpenCV font scale (0.5 gives ~18 px lines).
TextAtlas makeTextAtlas(double font_scale);

}  // namespace ctr::render
