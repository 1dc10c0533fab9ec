// Built when this tree has no anatomy module yet: the forbidden region then needs another
// NearestSurface (SphereCavity, or a caller's own).
#include "ctr/haptics/constraints.h"

namespace ctr::haptics {
std::shared_ptr<const NearestSurface> makeAnatomySurface(std::shared_ptr<const anatomy::Anatomy>) {
  return nullptr;
}
}  // namespace ctr::haptics
