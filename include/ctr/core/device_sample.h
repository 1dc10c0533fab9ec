#pragma once
// One tick's device sample as it was received: the hand's position and velocity, the buttons,
// the device's status bits and sequence number. The haptics log (v1) and the session log (v2)
// embed it in their records and write it with one field list (visitDeviceSample), in the same
// place and order in both formats.

#include <cstdint>
#include <type_traits>

#include "ctr/core/snapshots.h"

namespace ctr::core {

struct DeviceSample {
  Vec3 p_D{};                 ///< hand position, device frame [m]
  Vec3 v_D{};                 ///< hand velocity, device frame [m/s]
  std::uint32_t buttons = 0;  ///< button bits
  std::uint32_t status = 0;   ///< haptics::wire::StatusBits
  std::uint32_t seq = 0;      ///< the device's sequence number of the state
};
static_assert(std::is_trivially_copyable_v<DeviceSample>);

/// The sample's fields in file order, for a core::FieldVisitor (log formats v1 and v2).
template <class Visitor, class S>
void visitDeviceSample(Visitor& f, S& s) {
  f.vec("p_D", s.p_D);
  f.vec("v_D", s.v_D);
  f("buttons", s.buttons);
  f("device_status", s.status);
  f("device_seq", s.seq);
}

}  // namespace ctr::core
