// The simulated device's pseudo-terminal: the port the host's serial driver opens (raw mode on
// both ends, the master non-blocking), with an optional stable symlink to its name.
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "sim_device_impl.h"

namespace ctr::haptics {

void SimulatedDevice::Impl::openPty() {
  termios tio{};
  char name[256] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) {
    throw std::runtime_error(std::string("device-sim: openpty failed: ") + std::strerror(errno));
  }
  // Raw mode on both ends: no line discipline, no XON/XOFF, no echo (binary frames).
  for (int fd : {slave, master}) {
    tcgetattr(fd, &tio);
    cfmakeraw(&tio);
    tcsetattr(fd, TCSANOW, &tio);
  }
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  {
    std::lock_guard<std::mutex> lk(mu);
    slave_name = name;
  }
  if (!opt.link_path.empty()) {
    ::unlink(opt.link_path.c_str());
    if (::symlink(slave_name.c_str(), opt.link_path.c_str()) != 0) {
      throw std::runtime_error("device-sim: cannot link " + opt.link_path + " to " + slave_name +
                               ": " + std::strerror(errno));
    }
  }
  rx.reset();
}

void SimulatedDevice::Impl::closePty() {
  if (!opt.link_path.empty()) ::unlink(opt.link_path.c_str());
  if (master >= 0) ::close(master);
  if (slave >= 0) ::close(slave);
  master = slave = -1;
}

void SimulatedDevice::Impl::writeRaw(const std::uint8_t* p, std::size_t n) {
  if (master < 0) return;
  const ssize_t w = ::write(master, p, n);
  (void)w;  // a full pty buffer (nobody reading) drops the frame, as a USB link would
}

std::size_t SimulatedDevice::Impl::readRaw(std::uint8_t* p, std::size_t n) {
  const ssize_t r = ::read(master, p, n);  // non-blocking: nothing waiting reads as 0 bytes
  return r > 0 ? static_cast<std::size_t>(r) : 0;
}

}  // namespace ctr::haptics
