#include "log_v1.h"

#include <cstring>

namespace ctr::haptics::v1 {
namespace {

// The v1 record's layout, in file order (its writer's field list until 2026-12-25), read into
// today's record. `skip` is a field v1 stored that today's record has no place for.
struct Reader {
  const std::uint8_t* p;
  template <class T>
  void operator()(T& v) {
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  void vec(core::Vec3& v) {
    for (double& x : v) (*this)(x);
  }
  template <class T>
  void skip() {
    p += sizeof(T);
  }
};

template <class In>
void layout(In& in, LogRecord& r) {
  in(r.tick);
  in(r.t_s);
  in(r.latency_s);
  in.vec(r.device.p_D);
  in.vec(r.device.v_D);
  in(r.device.buttons);
  in(r.device.status);
  in(r.device.seq);
  in(r.haptic_mode);  // v1: mode
  in(r.fault);
  in.vec(r.p_W);
  in.vec(r.f_D);
  in.vec(r.f_gvf_D);
  in.vec(r.f_frvf_D);
  in(r.d_path);
  in(r.d_wall);
  in.template skip<std::uint64_t>();  // v1: ik_seq
  in.vec(r.ik_tip_W);
  in(r.n_q);  // v1: ik_n_q
  for (double& q : r.ik_q) in(q);
  in(r.ik_cost);
  in(r.ik_d_col);
  in(r.ik_d_sta);
}

struct Counter {
  std::size_t n = 0;
  template <class T>
  void operator()(T&) {
    n += sizeof(T);
  }
  void vec(core::Vec3&) { n += 3 * sizeof(double); }
  template <class T>
  void skip() {
    n += sizeof(T);
  }
};

}  // namespace

std::size_t recordBytes() {
  static const std::size_t n = [] {
    Counter c;
    LogRecord r;
    layout(c, r);
    return c.n;
  }();
  return n;
}

void decodeRecord(const std::uint8_t* in, LogRecord& r) {
  r = LogRecord{};
  Reader rd{in};
  layout(rd, r);
}

}  // namespace ctr::haptics::v1
