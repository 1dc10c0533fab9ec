#include "ctr/roadmap/command.h"

#include <stdexcept>

#include "ctr/roadmap/synthetic.h"
#if defined(CTR_ROADMAP_WITH_SCENE) && defined(CTR_ROADMAP_WITH_KINEMATICS)
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#endif

namespace ctr::roadmap {

SamplingProblem problemForScene(const std::string& scene, AcceptThresholds* defaults) {
  if (scene == "synthetic") {
    if (defaults) *defaults = AcceptThresholds{};
    return syntheticProblem();
  }
#if defined(CTR_ROADMAP_WITH_SCENE) && defined(CTR_ROADMAP_WITH_KINEMATICS)
  const scene::Scene s = scene == "default" ? scene::defaultScene() : scene::loadScene(scene);
  if (defaults) *defaults = sceneThresholds(s);
  return sceneProblem(s);
#else
  throw std::runtime_error("--scene " + scene +
                           ": this build has no scene support (kinematics/anatomy/scene "
                           "modules missing); only 'synthetic' is available");
#endif
}

BuildRequest makeBuildRequest(const BuildCliOptions& o, const AcceptThresholds& defaults) {
  BuildRequest q;
  q.out_path = o.out;
  AcceptThresholds thr = defaults;
  if (o.d_col_mm) thr.d_col = *o.d_col_mm * 1e-3;
  if (o.d_sta_deg) thr.d_sta = *o.d_sta_deg * kPi / 180.0;
  const std::uint64_t total = o.vertices ? *o.vertices : 209715ull * o.gammas.size();
  q.stages = makeSchedule(o.gammas, total, thr);
  if (o.seed) {
    q.random.seeded = true;
    q.random.seed = *o.seed;
  } else {
    drawEntropy(q.random);
  }
  q.random.block_size = o.block_size;
  q.edges.k_e = o.k_e;
  q.edges.eps_cl = o.eps_cl_mm * 1e-3;
  q.edges.max_candidates = o.max_candidates;
  q.threads = o.threads;
  q.force = o.force;
  return q;
}

}  // namespace ctr::roadmap
