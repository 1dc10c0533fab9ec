#pragma once
// Writing a whole buffer to a file descriptor: ::write until every byte is out, retrying on
// EINTR and after short writes (a write to a regular file may be short on a full disk or under a
// signal). The one loop behind the roadmap journal, the roadmap file and the session log.
// Header only; the standard library and POSIX <unistd.h>.

#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ctr::core {

/// Writes n bytes from p to fd. Throws std::runtime_error("<what>: write failed: <strerror>")
/// on an error other than EINTR (what: the file, as the caller wants it named); the bytes
/// written before the error stay written.
inline void writeAll(int fd, const void* p, std::size_t n, const std::string& what) {
  const auto* b = static_cast<const unsigned char*>(p);
  while (n > 0) {
    const ssize_t k = ::write(fd, b, n);
    if (k < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(what + ": write failed: " + std::strerror(errno));
    }
    b += k;
    n -= static_cast<std::size_t>(k);
  }
}

}  // namespace ctr::core
