#pragma once
// The real sampler: the torsionally compliant kinematics and the anatomy of a scene.
// Per sample, cheapest test first: one tip-to-base pass with J_TB and the shape at
// eps_Arc,FK (gives alpha^B, S, the centre line); reject if S <= 0 (locally unstable); d_col (1)
// with early exit below d_col^thres; then d_sta (4) by stabilityFast (SPEC 1.4).
// Available when ctr_roadmap is built with the kinematics, anatomy and scene modules
// (CTR_ROADMAP_WITH_SCENE).

#include "ctr/roadmap/roadmap.h"
#include "ctr/roadmap/sampler.h"
#include "ctr/scene/scene.h"

namespace ctr::roadmap {

/// Sampling problem of a scene (robot, anatomy, base pose, discretisations). The scene's
/// thresholds are the default acceptance thresholds (sceneThresholds).
SamplingProblem sceneProblem(const scene::Scene& scene);

/// (7)'s thresholds of a scene.
AcceptThresholds sceneThresholds(const scene::Scene& scene);

/// What the scene says about its roadmap build: thresholds, `roadmap: gamma_phi:` and
/// `roadmap: edges:` (empty where it says nothing).
SceneBuildDefaults sceneBuildDefaults(const scene::Scene& scene);

/// The identity a roadmap of this scene must carry (robot, anatomy and scene hashes): what
/// Roadmap::open checks for every command and session that uses the scene's roadmap.
ExpectedIdentity sceneIdentity(const scene::Scene& scene);

}  // namespace ctr::roadmap
