#include "text_atlas.h"

#include <algorithm>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace ctr::render {

TextAtlas makeTextAtlas(double font_scale) {
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const int thickness = font_scale >= 0.75 ? 2 : 1;
  TextAtlas a;
  a.pad = 2;
  int ascent = 0, descent = 0;
  for (int c = 32; c < 127; ++c) {
    int baseline = 0;
    const cv::Size s = cv::getTextSize(std::string(1, static_cast<char>(c)), font, font_scale,
                                       thickness, &baseline);
    ascent = std::max(ascent, s.height);
    descent = std::max(descent, baseline);
    TextAtlas::Glyph& g = a.glyphs[static_cast<std::size_t>(c - 32)];
    g.advance = std::max(s.width, 1);
    g.width = g.advance + 2 * a.pad;
  }
  a.height = ascent + descent + 2 * a.pad;
  int x = 0;
  for (TextAtlas::Glyph& g : a.glyphs) {
    g.x = x;
    x += g.width;
  }
  a.solid_x = x;
  a.width = x + 4;
  cv::Mat m(a.height, a.width, CV_8UC1, cv::Scalar(0));
  for (int c = 32; c < 127; ++c) {
    const TextAtlas::Glyph& g = a.glyphs[static_cast<std::size_t>(c - 32)];
    cv::Mat cell = m(cv::Rect(g.x, 0, g.width, a.height));
    cv::putText(cell, std::string(1, static_cast<char>(c)), cv::Point(a.pad, a.pad + ascent), font,
                font_scale, cv::Scalar(255), thickness, cv::LINE_AA);
  }
  m(cv::Rect(a.solid_x, 0, 4, 4)).setTo(cv::Scalar(255));
  a.pixels.assign(m.datastart, m.dataend);
  return a;
}

}  // namespace ctr::render
