// MP4 through OpenCV's VideoWriter (FFmpeg backend on Debian 12). Encoding runs on its own
// thread (a queue of up to kQueue frames), so that rendering the next frame and encoding the last
// overlap; the thread's failure is handed back to the caller by the next write() or close().
#include "ctr/render/video.h"

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace ctr::render {
namespace {
constexpr std::size_t kQueue = 3;
}

struct VideoWriter::Impl {
  cv::VideoWriter writer;
  std::string path, codec;
  int width = 0, height = 0;
  long frames = 0;
  // Hand-over to the encoder thread: filled frames in order, spare buffers for reuse.
  std::mutex mutex;
  std::condition_variable cv;
  std::deque<std::vector<std::uint8_t>> queue, spare;
  bool closing = false;
  std::exception_ptr error;
  std::thread thread;

  void run() {
    cv::Mat bgr;
    for (;;) {
      std::vector<std::uint8_t> rgba;
      {
        std::unique_lock<std::mutex> lock(mutex);
        cv.wait(lock, [&] { return !queue.empty() || closing; });
        if (queue.empty()) return;
        rgba = std::move(queue.front());
        queue.pop_front();
      }
      try {
        const cv::Mat m(height, width, CV_8UC4, rgba.data());
        cv::cvtColor(m, bgr, cv::COLOR_RGBA2BGR);
        writer.write(bgr);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        spare.push_back(std::move(rgba));
      }
      cv.notify_all();
    }
  }

  void rethrow() {
    std::lock_guard<std::mutex> lock(mutex);
    if (error) {
      const std::exception_ptr e = error;
      error = nullptr;
      std::rethrow_exception(e);
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, double fps, int width, int height,
                         const std::string& codec)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->width = width;
  impl_->height = height;
  if (width <= 0 || height <= 0 || width % 2 || height % 2) {
    throw ImageFileError(path + ": video size must be positive and even, got " +
                         std::to_string(width) + "x" + std::to_string(height));
  }
  const std::vector<std::string> tries =
      codec.empty() ? std::vector<std::string>{"avc1", "mp4v"} : std::vector<std::string>{codec};
  for (const std::string& c : tries) {
    if (c.size() != 4) continue;
    const int fourcc = cv::VideoWriter::fourcc(c[0], c[1], c[2], c[3]);
    if (impl_->writer.open(path, cv::CAP_FFMPEG, fourcc, fps, cv::Size(width, height), true)) {
      impl_->codec = c;
      break;
    }
  }
  if (impl_->codec.empty()) {
    throw ImageFileError(path + ": cannot open an MP4 writer (tried " +
                         (codec.empty() ? std::string("avc1, mp4v") : codec) +
                         "; OpenCV's FFmpeg backend missing, or the directory not writable?)");
  }
  impl_->thread = std::thread([this] { impl_->run(); });
}

VideoWriter::~VideoWriter() {
  try {
    close();
  } catch (...) {  // a destructor does not throw; close() reports to callers that ask
  }
}

void VideoWriter::write(const Image& image) {
  if (image.width != impl_->width || image.height != impl_->height) {
    throw std::invalid_argument("VideoWriter::write: frame size differs from the video's");
  }
  if (!impl_->thread.joinable()) throw std::logic_error("VideoWriter::write after close");
  impl_->rethrow();
  std::vector<std::uint8_t> buf;
  {
    std::unique_lock<std::mutex> lock(impl_->mutex);
    impl_->cv.wait(lock, [&] { return impl_->queue.size() < kQueue || impl_->error; });
    if (!impl_->spare.empty()) {
      buf = std::move(impl_->spare.front());
      impl_->spare.pop_front();
    }
  }
  impl_->rethrow();
  buf.assign(image.rgba.begin(), image.rgba.end());
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->queue.push_back(std::move(buf));
  }
  impl_->cv.notify_all();
  ++impl_->frames;
}

void VideoWriter::close() {
  if (!impl_ || !impl_->thread.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->closing = true;
  }
  impl_->cv.notify_all();
  impl_->thread.join();
  impl_->writer.release();
  impl_->rethrow();
}

const std::string& VideoWriter::codec() const { return impl_->codec; }
long VideoWriter::frames() const { return impl_->frames; }

}  // namespace ctr::render
