#pragma once
// A guidance path's samples as CSV (`ctrguide plan --csv`): one row per sample with its tip in
// the world frame [mm], nearest path vertex, phi [mm], alpha^T and alpha^B [deg]. The header
// names the columns: index,x_mm,y_mm,z_mm,vertex,phi0_mm..,alpha_tip0_deg..,alpha_base0_deg..

#include <ostream>
#include <vector>

#include "ctr/planner/planner.h"

namespace ctr::planner {

/// Writes the header and one row per sample for a robot of num_sections sections and num_tubes
/// tubes. The stream's state tells the caller whether it succeeded.
void writePathCsv(std::ostream& out, const std::vector<PathSample>& samples, int num_sections,
                  int num_tubes);

}  // namespace ctr::planner
