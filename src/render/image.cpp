// PNG files and the golden-image comparison, through OpenCV (kept inside the module).
#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "ctr/render/image.h"

namespace ctr::render {
namespace {

cv::Mat wrap(const Image& image) {
  return cv::Mat(image.height, image.width, CV_8UC4, const_cast<std::uint8_t*>(image.rgba.data()));
}

// Mean SSIM map of two 8-bit single-channel images (Wang et al. 2004: Gaussian 11x11, sigma 1.5,
// K1 = 0.01, K2 = 0.03), as OpenCV's own tutorial computes it.
cv::Mat ssimMap(const cv::Mat& a8, const cv::Mat& b8) {
  const double c1 = 6.5025, c2 = 58.5225;  // (K L)^2, L = 255
  cv::Mat a, b;
  a8.convertTo(a, CV_32F);
  b8.convertTo(b, CV_32F);
  const cv::Size k(11, 11);
  cv::Mat mu_a, mu_b, aa, bb, ab;
  cv::GaussianBlur(a, mu_a, k, 1.5);
  cv::GaussianBlur(b, mu_b, k, 1.5);
  cv::GaussianBlur(a.mul(a), aa, k, 1.5);
  cv::GaussianBlur(b.mul(b), bb, k, 1.5);
  cv::GaussianBlur(a.mul(b), ab, k, 1.5);
  const cv::Mat mu_aa = mu_a.mul(mu_a), mu_bb = mu_b.mul(mu_b), mu_ab = mu_a.mul(mu_b);
  const cv::Mat s_aa = aa - mu_aa, s_bb = bb - mu_bb, s_ab = ab - mu_ab;
  cv::Mat num = (2 * mu_ab + c1).mul(2 * s_ab + c2);
  cv::Mat den = (mu_aa + mu_bb + c1).mul(s_aa + s_bb + c2);
  cv::Mat map;
  cv::divide(num, den, map);
  return map;
}

}  // namespace

void writePng(const std::string& path, const Image& image) {
  if (image.empty() || image.rgba.size() != 4u * image.width * image.height) {
    throw ImageFileError(path + ": empty or malformed image");
  }
  const cv::Mat rgba = wrap(image);
  bool opaque = true;
  for (std::size_t i = 3; i < image.rgba.size() && opaque; i += 4) opaque = image.rgba[i] == 255;
  cv::Mat out;
  cv::cvtColor(rgba, out, opaque ? cv::COLOR_RGBA2BGR : cv::COLOR_RGBA2BGRA);
  bool ok = false;
  try {
    ok = cv::imwrite(path, out, {cv::IMWRITE_PNG_COMPRESSION, 6});
  } catch (const cv::Exception& e) {
    throw ImageFileError(path + ": " + e.what());
  }
  if (!ok)
    throw ImageFileError(path + ": cannot write the PNG (directory missing or not writable?)");
}

Image readImage(const std::string& path) {
  const cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw ImageFileError(path + ": cannot read the image");
  cv::Mat rgba;
  switch (m.channels()) {
    case 1:
      cv::cvtColor(m, rgba, cv::COLOR_GRAY2RGBA);
      break;
    case 3:
      cv::cvtColor(m, rgba, cv::COLOR_BGR2RGBA);
      break;
    case 4:
      cv::cvtColor(m, rgba, cv::COLOR_BGRA2RGBA);
      break;
    default:
      throw ImageFileError(path + ": unexpected channel count");
  }
  if (rgba.depth() != CV_8U) rgba.convertTo(rgba, CV_8U, 1.0 / 257.0);
  Image img;
  img.width = rgba.cols;
  img.height = rgba.rows;
  img.rgba.assign(rgba.datastart, rgba.dataend);
  return img;
}

ImageComparison compareImages(const Image& a, const Image& b) {
  ImageComparison c;
  c.same_size = a.width == b.width && a.height == b.height && !a.empty();
  if (!c.same_size) return c;
  cv::Mat ra, rb, ga, gb;
  cv::cvtColor(wrap(a), ra, cv::COLOR_RGBA2RGB);
  cv::cvtColor(wrap(b), rb, cv::COLOR_RGBA2RGB);
  cv::cvtColor(ra, ga, cv::COLOR_RGB2GRAY);
  cv::cvtColor(rb, gb, cv::COLOR_RGB2GRAY);
  const cv::Mat map = ssimMap(ga, gb);
  c.ssim = cv::mean(map)[0];
  constexpr int kTile = 16;
  c.ssim_min_tile = 1.0;
  for (int y = 0; y < map.rows; y += kTile) {
    for (int x = 0; x < map.cols; x += kTile) {
      const cv::Rect r(x, y, std::min(kTile, map.cols - x), std::min(kTile, map.rows - y));
      c.ssim_min_tile = std::min(c.ssim_min_tile, cv::mean(map(r))[0]);
    }
  }
  const double sq = cv::norm(ra, rb, cv::NORM_L2SQR);
  const double mse = sq / (3.0 * a.width * a.height);
  c.psnr_db =
      mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : std::numeric_limits<double>::infinity();
  c.max_abs = cv::norm(ra, rb, cv::NORM_INF);
  return c;
}

bool passes(const ImageComparison& c, const GoldenTolerance& t) {
  return c.same_size && c.ssim >= t.min_ssim && c.ssim_min_tile >= t.min_tile_ssim;
}

}  // namespace ctr::render
