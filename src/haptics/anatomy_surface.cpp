// The forbidden region over the real anatomy: ctr::anatomy::Anatomy::nearest (thread safe,
// allocation free). A cavity wall's inside is free (permitted direction: against its outward
// normal); a forbidden structure's outside is free (along its normal). Crossing is judged from
// the nearest vertex's normal, which is cheap enough for 1 kHz.
#include "ctr/anatomy/anatomy.h"
#include "ctr/haptics/constraints.h"

namespace ctr::haptics {
namespace {
class AnatomySurface final : public NearestSurface {
 public:
  explicit AnatomySurface(std::shared_ptr<const anatomy::Anatomy> a) : a_(std::move(a)) {}
  SurfaceHit nearest(const Eigen::Vector3d& p_W) const override {
    SurfaceHit hit;
    const anatomy::NearestResult r = a_->nearest(p_W);
    if (r.mesh < 0) return hit;
    const bool cavity = a_->meshRole(r.mesh) == anatomy::MeshRole::kCavityWall;
    const double nn = r.normal_W.norm();
    const Eigen::Vector3d n = nn > 0 ? Eigen::Vector3d(r.normal_W / nn) : Eigen::Vector3d::Zero();
    hit.valid = true;
    hit.distance = r.distance;
    hit.point_W = r.point_W;
    hit.permitted_W = cavity ? Eigen::Vector3d(-n) : n;
    hit.penetrated = (p_W - r.point_W).dot(hit.permitted_W) < 0.0;
    return hit;
  }

 private:
  std::shared_ptr<const anatomy::Anatomy> a_;
};
}  // namespace

std::shared_ptr<const NearestSurface> makeAnatomySurface(
    std::shared_ptr<const anatomy::Anatomy> anatomy) {
  if (!anatomy) return nullptr;
  return std::make_shared<AnatomySurface>(std::move(anatomy));
}
}  // namespace ctr::haptics
