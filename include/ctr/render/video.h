#pragma once
// MP4 videos from rendered images (OpenCV's VideoWriter with FFmpeg behind it, kept inside the
// module). H.264 ('avc1') when this OpenCV/FFmpeg can encode it, else MPEG-4 part 2 ('mp4v').

#include <memory>
#include <string>

#include "ctr/render/image.h"

namespace ctr::render {

class VideoWriter {
 public:
  /// Opens path for width x height frames at fps. codec: "avc1", "mp4v" or "" (the first that
  /// opens, in that order). Throws ImageFileError naming the file when none opens.
  VideoWriter(const std::string& path, double fps, int width, int height,
              const std::string& codec = "");
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends one frame (same size as opened; throws std::invalid_argument otherwise).
  void write(const Image& image);
  /// Finishes the file (also done by the destructor).
  void close();
  /// The codec in use ("avc1" or "mp4v").
  const std::string& codec() const;
  long frames() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ctr::render
