#pragma once
// A plain RGBA picture (what the renderer returns) and what is done with one: PNG files and the
// golden-image comparison (SSIM; docs/render.md says which measure and why). OpenCV stays inside
// the module: these are the only image types its users see.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace ctr::render {

/// 8-bit RGBA, rows top first, no padding: pixel (x, y) is rgba[4 * (y * width + x) + c].
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  bool empty() const { return width <= 0 || height <= 0; }
};

/// An image file that cannot be written or read (std::runtime_error naming the file).
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes a PNG (RGB when every alpha is 255, else RGBA). Throws ImageFileError.
void writePng(const std::string& path, const Image& image);
/// Reads a PNG or any format OpenCV's imgcodecs knows, as RGBA. Throws ImageFileError.
Image readImage(const std::string& path);

/// How alike two images are (RGB; alpha ignored).
struct ImageComparison {
  bool same_size = false;
  double ssim = 0;           ///< mean SSIM of the luma, Gaussian 11x11 sigma 1.5 (Wang 2004)
  double ssim_min_tile = 0;  ///< lowest mean SSIM over 16x16-pixel tiles: catches local changes
  double psnr_db = 0;        ///< PSNR of RGB [dB] (inf when identical), for reports
  double max_abs = 0;        ///< largest channel difference [0, 255]
};
/// Compares a render with its reference (both the same size, else same_size is false).
ImageComparison compareImages(const Image& a, const Image& b);

/// Thresholds of a golden-image check (docs/render.md: measured margins; another rasteriser,
/// softpipe, scores >= 0.995 / 0.92 on the golden frames, a robot 1 mm back <= 0.74 per tile).
struct GoldenTolerance {
  double min_ssim = 0.99;
  double min_tile_ssim = 0.85;
};
/// Whether a comparison passes the tolerance.
bool passes(const ImageComparison& c, const GoldenTolerance& t = {});

}  // namespace ctr::render
