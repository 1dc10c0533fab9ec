// Without the renderer module: no trajectory pictures (the study's other outputs are written).
#include "ctr/study/study.h"

namespace ctr::study {

bool writeTrajectories(const StudyResult&, const std::string&, int, std::string& why) {
  why = "this build has no renderer (ctr_render)";
  return false;
}

}  // namespace ctr::study
