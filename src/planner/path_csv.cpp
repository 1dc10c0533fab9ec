#include "ctr/planner/path_csv.h"

#include <cstdio>

#include "ctr/core/units.h"

namespace ctr::planner {

void writePathCsv(std::ostream& out, const std::vector<PathSample>& samples, int ns, int nt) {
  out << "index,x_mm,y_mm,z_mm,vertex";
  for (int k = 0; k < ns; ++k) out << ",phi" << k << "_mm";
  for (int i = 0; i < nt; ++i) out << ",alpha_tip" << i << "_deg";
  for (int i = 0; i < nt; ++i) out << ",alpha_base" << i << "_deg";
  out << "\n";
  char buf[64];
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const PathSample& p = samples[j];
    std::snprintf(buf, sizeof buf, "%zu,%.6f,%.6f,%.6f,%u", j, p.p_W.x() * 1e3, p.p_W.y() * 1e3,
                  p.p_W.z() * 1e3, p.vertex);
    out << buf;
    for (int k = 0; k < ns; ++k) out << ',' << p.phi[static_cast<std::size_t>(k)] * 1e3;
    for (int i = 0; i < nt; ++i)
      out << ',' << p.alpha_tip[static_cast<std::size_t>(i)] / core::kDegToRad;
    for (int i = 0; i < nt; ++i)
      out << ',' << p.alpha_base[static_cast<std::size_t>(i)] / core::kDegToRad;
    out << "\n";
  }
}

}  // namespace ctr::planner
