#include "ctr/session/plan_improver.h"

#include <stdexcept>
#include <utility>

namespace ctr::session {
namespace {

std::unique_ptr<roadmap::SampleEvaluator> evaluatorOf(const planner::Planner* p) {
  if (!p) throw std::invalid_argument("plan improver: no planner");
  auto ev = p->makeEvaluator();
  if (!ev) throw std::invalid_argument("plan improver: the planner's problem has no evaluator");
  return ev;
}

}  // namespace

InlinePlanImprover::InlinePlanImprover(std::shared_ptr<const planner::Planner> planner)
    : planner_(std::move(planner)), evaluator_(evaluatorOf(planner_.get())) {}

void InlinePlanImprover::submit(std::uint64_t id, planner::PlanResult first_stage) {
  planner_->improve(first_stage, *evaluator_);
  ready_.emplace(id, std::move(first_stage));
}

std::optional<planner::PlanResult> InlinePlanImprover::take(std::uint64_t id) {
  if (!ready_) return std::nullopt;
  std::optional<planner::PlanResult> out;
  if (ready_->first == id) out = std::move(ready_->second);
  ready_.reset();
  return out;
}

AsyncPlanImprover::AsyncPlanImprover(std::shared_ptr<const planner::Planner> planner)
    : planner_(std::move(planner)), evaluator_(evaluatorOf(planner_.get())) {
  worker_ = std::thread([this] { run(); });
}

AsyncPlanImprover::~AsyncPlanImprover() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void AsyncPlanImprover::submit(std::uint64_t id, planner::PlanResult first_stage) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    pending_.emplace(id, std::move(first_stage));
  }
  cv_.notify_all();
}

std::optional<planner::PlanResult> AsyncPlanImprover::take(std::uint64_t id) {
  std::lock_guard<std::mutex> lock(mu_);
  if (!ready_) return std::nullopt;
  std::optional<planner::PlanResult> out;
  if (ready_->first == id) out = std::move(ready_->second);
  ready_.reset();
  return out;
}

bool AsyncPlanImprover::waitIdle(std::uint64_t id) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !pending_ && !running_; });
  return ready_ && ready_->first == id;
}

long AsyncPlanImprover::finished() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finished_;
}

void AsyncPlanImprover::run() {
  std::unique_lock<std::mutex> lock(mu_);
  while (true) {
    cv_.wait(lock, [&] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    std::pair<std::uint64_t, planner::PlanResult> job = std::move(*pending_);
    pending_.reset();
    running_ = true;
    lock.unlock();
    planner_->improve(job.second, *evaluator_);  // the worker's evaluator: no lock shared
    lock.lock();
    running_ = false;
    ++finished_;
    ready_ = std::move(job);
    cv_.notify_all();
  }
}

}  // namespace ctr::session
