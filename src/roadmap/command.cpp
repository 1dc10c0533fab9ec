#include "ctr/roadmap/command.h"

#include <algorithm>
#include <stdexcept>

#include "ctr/roadmap/synthetic.h"
#if defined(CTR_ROADMAP_WITH_SCENE) && defined(CTR_ROADMAP_WITH_KINEMATICS)
#include "ctr/core/units.h"
#include "ctr/roadmap/scene_evaluator.h"
#include "ctr/scene/scene.h"
#endif

namespace ctr::roadmap {

std::vector<double> defaultGammas() { return {0.25, 0.3, 0.35, 0.5, 1.0}; }

EdgeRule defaultEdgeRule() { return EdgeRule::kMutual; }

GoalSpec defaultGoal(std::uint64_t total, std::size_t num_targets,
                     const AcceptThresholds& thresholds) {
  GoalSpec g;
  g.thresholds = thresholds;
  if (num_targets == 0) return g;
  g.budget = std::min<std::uint64_t>(total / 100, kGoalVerticesPerTarget * num_targets);
  return g;
}

SamplingProblem problemForScene(const std::string& scene, SceneBuildDefaults* defaults) {
  if (scene == "synthetic") {
    if (defaults) *defaults = SceneBuildDefaults{};
    return syntheticProblem();
  }
#if defined(CTR_ROADMAP_WITH_SCENE) && defined(CTR_ROADMAP_WITH_KINEMATICS)
  const scene::Scene s = scene == "default" ? scene::defaultScene() : scene::loadScene(scene);
  if (defaults) *defaults = sceneBuildDefaults(s);
  return sceneProblem(s);
#else
  throw std::runtime_error("--scene " + scene +
                           ": this build has no scene support (kinematics/anatomy/scene "
                           "modules missing); only 'synthetic' is available");
#endif
}

BuildRequest makeBuildRequest(const BuildCliOptions& o, const SceneBuildDefaults& scene) {
  BuildRequest q;
  q.out_path = o.out;
  AcceptThresholds thr = scene.thresholds;
  const std::vector<double>& scene_gammas = scene.gammas;
  if (o.d_col_mm) thr.d_col = *o.d_col_mm * 1e-3;
  if (o.d_sta_deg) thr.d_sta = core::degToRad(*o.d_sta_deg);
  const std::vector<double> gammas = !o.gammas.empty()       ? o.gammas
                                     : !scene_gammas.empty() ? scene_gammas
                                                             : defaultGammas();
  const std::uint64_t total = o.vertices ? *o.vertices : 209715ull * gammas.size();
  // The goal stage's budget comes out of the total: the gamma stages sample the rest.
  q.goal = defaultGoal(total, scene.num_targets, thr);
  q.stages = makeSchedule(gammas, total - q.goal.budget, thr);
  if (o.seed) {
    q.random.seeded = true;
    q.random.seed = *o.seed;
  } else {
    drawEntropy(q.random);
  }
  q.random.block_size = o.block_size;
  q.edges.k_e = o.k_e;
  q.edges.eps_cl = o.eps_cl_mm * 1e-3;
  q.goal.link_eps_cl = q.edges.eps_cl;
  if (o.bridges && q.goal.budget > 0) {
    q.goal.explore_evaluations = kExploreEvaluations;
    q.goal.bridge_budget = q.goal.budget;  // at most as many again
  }
  q.edges.rule = o.edge_rule ? *o.edge_rule : scene.edges ? *scene.edges : defaultEdgeRule();
  q.edges.max_candidates = o.max_candidates;
  q.threads = o.threads;
  q.force = o.force;
  return q;
}

}  // namespace ctr::roadmap
