#pragma once
// Forwarding header: the seqlock is ctr::core::Seqlock (include/ctr/core/seqlock.h), shared with
// the haptics module. Kept so that code naming ctr/ik/seqlock.h and ik::Seqlock still compiles.
#include "ctr/core/seqlock.h"

namespace ctr::ik {
using core::Seqlock;
}  // namespace ctr::ik
