#pragma once
// `ctrguide roadmap info`: vertices per gamma_phi, edges, degree histogram, connected
// components, acceptance per gamma_phi, build times, file size; text or JSON.

#include <string>

#include "ctr/roadmap/roadmap.h"

namespace ctr::roadmap {

/// Human-readable (json = false) or JSON description of an opened roadmap.
std::string describeRoadmap(const Roadmap& roadmap, bool json);

}  // namespace ctr::roadmap
