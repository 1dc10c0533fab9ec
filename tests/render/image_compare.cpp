// image_compare A.png B.png: the golden measure of the renderer's tests (render::compareImages,
// render::GoldenTolerance: mean SSIM >= 0.99, worst 16x16 tile >= 0.85) for shell tests. Prints
// the measures; exit 0 when they pass, 1 when not, 2 on bad input.
#include <cstdio>
#include <exception>

#include "ctr/render/image.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: image_compare A.png B.png\n");
    return 2;
  }
  try {
    const ctr::render::Image a = ctr::render::readImage(argv[1]);
    const ctr::render::Image b = ctr::render::readImage(argv[2]);
    const ctr::render::ImageComparison c = ctr::render::compareImages(a, b);
    if (!c.same_size) {
      std::printf("sizes differ: %dx%d and %dx%d\n", a.width, a.height, b.width, b.height);
      return 1;
    }
    std::printf("ssim %.6f worst_tile %.6f psnr_db %.2f max_abs %.0f\n", c.ssim, c.ssim_min_tile,
                c.psnr_db, c.max_abs);
    return ctr::render::passes(c) ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "image_compare: %s\n", e.what());
    return 2;
  }
}
