#include "ctr/planner/planner.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>

#include "ctr/core/clock.h"
#include "ctr/core/threads.h"
#include "ctr/core/units.h"
#include "ctr/planner/catmull_rom.h"
#include "ctr/planner/search_graph.h"
#include "ctr/planner/weight.h"
#include "ctr/roadmap/local_planner.h"

namespace ctr::planner {
namespace {

using Clock = std::chrono::steady_clock;

/// A small persistent pool: `size() - 1` workers plus the calling thread, each with its own
/// SearchData (index 0: the caller). run() hands tasks out through an atomic counter.
class SearchPool {
 public:
  explicit SearchPool(int threads) : data_(static_cast<std::size_t>(std::max(1, threads))) {
    for (int i = 1; i < static_cast<int>(data_.size()); ++i) {
      workers_.emplace_back([this, i] { work(i); });
    }
  }
  ~SearchPool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_work_.notify_all();
    for (auto& w : workers_) w.join();
  }
  int size() const { return static_cast<int>(data_.size()); }
  SearchData& data(int thread) { return data_[static_cast<std::size_t>(thread)]; }

  /// Runs fn(task, thread) for every task in [0, tasks); returns when all are done.
  void run(std::size_t tasks, const std::function<void(std::size_t, int)>& fn) {
    if (workers_.empty() || tasks <= 1) {
      for (std::size_t t = 0; t < tasks; ++t) fn(t, 0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = &fn;
      tasks_ = tasks;
      next_.store(0, std::memory_order_relaxed);
      busy_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    cv_work_.notify_all();
    drain(0);
    std::unique_lock<std::mutex> lock(mu_);
    cv_done_.wait(lock, [this] { return busy_ == 0; });
    job_ = nullptr;
  }

 private:
  void drain(int thread) {
    for (std::size_t t = next_.fetch_add(1); t < tasks_; t = next_.fetch_add(1)) (*job_)(t, thread);
  }
  void work(int thread) {
    std::uint64_t seen = 0;
    while (true) {
      {
        std::unique_lock<std::mutex> lock(mu_);
        cv_work_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      drain(thread);
      {
        std::lock_guard<std::mutex> lock(mu_);
        --busy_;
      }
      cv_done_.notify_one();
    }
  }
  std::vector<SearchData> data_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable cv_work_, cv_done_;
  const std::function<void(std::size_t, int)>* job_ = nullptr;
  std::size_t tasks_ = 0;
  std::atomic<std::size_t> next_{0};
  int busy_ = 0;
  std::uint64_t generation_ = 0;
  bool stop_ = false;
};

int poolSize(int threads) { return core::resolveThreads(threads, 0, 8); }

}  // namespace

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kFound:
      return "found";
    case PlanStatus::kNoCandidates:
      return "no_candidates";
    case PlanStatus::kNotConnected:
      return "not_connected";
    case PlanStatus::kNoSource:
      return "no_source";
  }
  return "?";
}

const char* toString(SourceMethod m) {
  switch (m) {
    case SourceMethod::kNone:
      return "none";
    case SourceMethod::kCriteria8:
      return "criteria8";
    case SourceMethod::kCoincident:
      return "coincident";
    case SourceMethod::kNearestFallback:
      return "nearest_fallback";
  }
  return "?";
}

struct Planner::Impl {
  roadmap::SamplingProblem problem;
  roadmap::VertexSet tips;  // tips only: what TipIndex reads
  std::unique_ptr<roadmap::TipIndex> tip_index;
  std::unique_ptr<SearchPool> pool;
  // Query scratch (guarded by mu).
  std::mutex mu;
  std::unique_ptr<roadmap::SampleEvaluator> evaluator;
  std::vector<std::uint32_t> found;
  std::vector<std::vector<Eigen::Vector3d>> cl;  // centre-line slots
  std::vector<Eigen::Vector3d> cl_current;
  // The graph in search order, with the landmark distances (Heuristic::kLandmarks).
  std::unique_ptr<SearchGraph> graph;
};

Planner::Planner(std::shared_ptr<const roadmap::Roadmap> rm, roadmap::SamplingProblem problem,
                 const Eigen::Isometry3d& X_WB, PlannerOptions options)
    : roadmap_(std::move(rm)), options_(options), X_WB_(X_WB), impl_(std::make_unique<Impl>()) {
  if (!roadmap_) throw PlannerError("planner: no roadmap");
  if (!(options_.heuristic_weight >= 1.0)) {
    throw std::invalid_argument("planner: heuristic weight must be >= 1");
  }
  if (!(options_.sample_step > 0)) throw std::invalid_argument("planner: sample step must be > 0");
  const roadmap::Roadmap& r = *roadmap_;
  const std::size_t n = r.numVertices();
  if (n >= kNoVertex) throw PlannerError("planner: too many vertices");
  // Admissibility of the tip-distance heuristic: every edge weight >= f_ee (float rounding
  // allowed through kHeuristicScale); and whether the joint lower bound holds as well.
  const roadmap::EdgeParams& ep = r.edgeParams();
  const double w_alpha_rad = core::radToDeg(ep.w_alpha);
  const roadmap::Dims dims = r.dims();
  std::size_t joint_bad = 0;
  std::ostringstream joint_msg;
  for (std::size_t i = 0; i < n; ++i) {
    const auto nb = r.neighbours(i);
    const auto pi = r.tip(i);
    for (std::size_t q = 0; q < nb.size; ++q) {
      const double w = nb.weights[q];
      const double f = (r.tip(nb.ids[q]) - pi).norm();
      const double lb =
          f + ep.w_phi * (r.phi(i) - r.phi(nb.ids[q])).cwiseAbs().sum() + w_alpha_rad * [&] {
            double sa = 0;
            for (int t = 0; t < dims.num_tubes; ++t) {
              sa += std::abs(core::wrapPiRound(r.alphaBase(i)[t] - r.alphaBase(nb.ids[q])[t]));
            }
            return sa;
          }();
      if (!(w >= kHeuristicScale * lb) && joint_bad++ == 0) {
        joint_msg.precision(9);
        joint_msg << "edge " << i << " - " << nb.ids[q] << " has weight " << w
                  << " below the joint lower bound " << lb;
      }
      if (!(w >= kHeuristicScale * f) || !std::isfinite(w)) {
        std::ostringstream m;
        m.precision(9);
        m << "planner: roadmap " << r.path() << " refused: edge " << i << " - " << nb.ids[q]
          << " has weight " << w << " below its tip distance f_ee = " << f
          << " m (every weight (9) must be >= f_ee for the A* heuristic to be admissible)";
        throw PlannerError(m.str());
      }
    }
  }
  joint_bound_ok_ = joint_bad == 0;
  if (options_.heuristic == Heuristic::kJointLowerBound && !joint_bound_ok_) {
    throw PlannerError("planner: roadmap " + r.path() +
                       " refused for the joint lower-bound heuristic: " + joint_msg.str() + " (" +
                       std::to_string(joint_bad) + " entries; use Heuristic::kTipDistance)");
  }
  std::uint32_t count = 0;
  component_ = roadmap::componentLabels(n, r.csrOffsets(), r.csrNeighbours(), &count);
  num_components_ = count;
  impl_->graph = std::make_unique<SearchGraph>(r, options_.vertex_order,
                                               options_.heuristic == Heuristic::kJointLowerBound);
  if (options_.heuristic == Heuristic::kLandmarks && n > 0 && options_.num_landmarks > 0) {
    // Farthest-first landmarks in the largest component, starting from its lowest id.
    std::vector<std::uint32_t> size(count, 0);
    for (auto c : component_) ++size[c];
    const auto big =
        static_cast<std::uint32_t>(std::max_element(size.begin(), size.end()) - size.begin());
    std::uint32_t first = 0;
    while (component_[first] != big) ++first;
    impl_->graph->computeLandmarks(first, options_.num_landmarks);
  }
  impl_->tips.dims = r.dims();
  impl_->tips.tip.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto p = r.tip(i);
    for (int d = 0; d < 3; ++d) impl_->tips.tip[3 * i + static_cast<std::size_t>(d)] = p[d];
  }
  impl_->tip_index = std::make_unique<roadmap::TipIndex>(impl_->tips);
  impl_->problem = std::move(problem);
  if (impl_->problem.make_evaluator) impl_->evaluator = impl_->problem.make_evaluator();
  impl_->pool = std::make_unique<SearchPool>(poolSize(options_.threads));
}

Planner::~Planner() = default;

int Planner::threads() const { return impl_->pool->size(); }

GraphView Planner::graph() const { return impl_->graph->view(); }

std::uint32_t Planner::searchId(std::uint32_t v) const { return impl_->graph->searchId(v); }

std::uint32_t Planner::roadmapId(std::uint32_t s) const { return impl_->graph->roadmapId(s); }

Configuration Planner::vertexConfiguration(std::uint32_t i) const {
  Configuration c;
  c.phi = roadmap_->phi(i);
  c.alpha_tip = roadmap_->alphaTip(i);
  c.alpha_base = roadmap_->alphaBase(i);
  c.p_WTip = X_WB_ * Eigen::Vector3d(roadmap_->tip(i));
  return c;
}

namespace {

/// One control point of the guidance curve: a tip and the joints its samples take.
struct Control {
  Eigen::Vector3d p_W;
  std::uint32_t vertex, path_index;
  const double *phi, *alpha_tip, *alpha_base;
};

/// Centripetal Catmull-Rom through the control points' tips; each sample takes the joints of
/// the nearer of its segment's two points.
void smoothControls(const PlannerOptions& options, const roadmap::Dims& dims,
                    const std::vector<Control>& ctl, std::vector<PathSample>& out, double& len) {
  std::vector<Eigen::Vector3d> tips_W;
  tips_W.reserve(ctl.size());
  for (const Control& c : ctl) tips_W.push_back(c.p_W);
  std::vector<int> kept;
  const std::vector<Eigen::Vector3d> pts = dedupe(tips_W, options.duplicate_tolerance, &kept);
  const std::vector<SplinePoint> spline = sampleCatmullRom(pts, options.sample_step, 0.5);
  out.resize(spline.size());
  len = 0;
  for (std::size_t i = 0; i < spline.size(); ++i) {
    const SplinePoint& sp = spline[i];
    PathSample& s = out[i];
    s.p_W = sp.p;
    const auto seg = static_cast<std::size_t>(sp.segment);
    std::size_t k = static_cast<std::size_t>(kept[seg]);
    if (seg + 1 < kept.size()) {
      const auto k1 = static_cast<std::size_t>(kept[seg + 1]);
      if ((sp.p - tips_W[k1]).norm() < (sp.p - tips_W[k]).norm()) k = k1;
    }
    const Control& c = ctl[k];
    s.vertex = c.vertex;
    s.path_index = c.path_index;
    for (int j = 0; j < dims.num_sections; ++j) s.phi[static_cast<std::size_t>(j)] = c.phi[j];
    for (int j = 0; j < dims.num_tubes; ++j) {
      s.alpha_tip[static_cast<std::size_t>(j)] = c.alpha_tip[j];
      s.alpha_base[static_cast<std::size_t>(j)] = c.alpha_base[j];
    }
    if (i > 0) len += (s.p_W - out[i - 1].p_W).norm();
  }
}

}  // namespace

std::unique_ptr<roadmap::SampleEvaluator> Planner::makeEvaluator() const {
  if (!impl_->problem.make_evaluator) return nullptr;
  return impl_->problem.make_evaluator();
}

bool Planner::hasEvaluator() const { return impl_->evaluator != nullptr; }

PlanResult Planner::plan(const Configuration& cur, const Eigen::Vector3d& p_WTarget) const {
  PlanResult res = planRaw(cur, p_WTarget);
  if (options_.post_process && impl_->evaluator) {
    std::lock_guard<std::mutex> lock(impl_->mu);
    improve(res, *impl_->evaluator);
  }
  return res;
}

// One planRaw call: the roadmap, the planner's scratch (under its mutex, held by planRaw) and
// the result being filled, with the four steps of the first stage as methods. Each step returns
// false when the result is final (its status says why).
struct Planner::Query {
  const Planner& planner;
  const roadmap::Roadmap& r;
  const roadmap::Dims dims;
  const roadmap::EdgeParams& ep;
  Impl& im;
  const PlannerOptions& options;
  const Eigen::Isometry3d& X_WB;
  const std::vector<std::uint32_t>& component;
  const Clock::time_point t_start;
  PlanResult& res;
  const double cl_step;
  const bool have_cl;             ///< the planner has an evaluator: h_cl in the source's (9)
  std::uint32_t src = kNoVertex;  ///< the source vertex, once found

  Query(const Planner& p, Clock::time_point start, PlanResult& result)
      : planner(p),
        r(*p.roadmap_),
        dims(r.dims()),
        ep(r.edgeParams()),
        im(*p.impl_),
        options(p.options_),
        X_WB(p.X_WB_),
        component(p.component_),
        t_start(start),
        res(result),
        cl_step(r.centrelineStep() > 0 ? r.centrelineStep() : im.problem.centreline_step),
        have_cl(im.evaluator != nullptr) {
    if (im.cl.size() < 1) im.cl.resize(1);
  }

  ConfigView vertexView(std::uint32_t v, const std::vector<Eigen::Vector3d>* cl) const {
    ConfigView c;
    c.phi = r.phi(v).data();
    c.alpha_base = r.alphaBase(v).data();
    c.tip = r.tip(v).data();
    c.centreline = cl;
    return c;
  }
  void vertexCentreline(std::uint32_t v, std::vector<Eigen::Vector3d>& out) const {
    im.evaluator->centreline(r.phi(v).data(), r.alphaTip(v).data(), cl_step, out);
  }

  bool source(const Configuration& cur);
  bool targets(const Eigen::Vector3d& p_WTarget);
  bool search();
  void smooth();
};

bool Planner::Query::source(const Configuration& cur) {
  // --- Source (8)-(9).
  const Eigen::Vector3d p_BCur = X_WB.inverse() * cur.p_WTip;
  res.source_h_cl = have_cl;
  ConfigView cv;
  cv.phi = cur.phi.data();
  cv.alpha_base = cur.alpha_base.data();
  cv.tip = p_BCur.data();
  if (have_cl) {
    im.evaluator->centreline(cur.phi.data(), cur.alpha_tip.data(), cl_step, im.cl_current);
    cv.centreline = &im.cl_current;
  }
  struct Cand {
    double lower;
    std::uint32_t v;
    PairTerms t;
  };
  std::vector<Cand> cands;
  im.tip_index->radius(p_BCur.data(), ep.eps_max, im.found);
  for (std::uint32_t v : im.found) {
    const PairTerms t = pairTerms(dims, cv, vertexView(v, nullptr));
    if (t.meets8(ep, /*ignore_eps_min=*/true)) cands.push_back({t.lowerWeight(ep), v, t});
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
    return a.lower != b.lower ? a.lower < b.lower : a.v < b.v;
  });
  double best_w = std::numeric_limits<double>::infinity();
  PairTerms best_t;
  // Branch and bound: h_cl (one shape pass per vertex) only while the cheap terms can still win.
  for (const Cand& c : cands) {
    if (!(c.lower < best_w)) break;
    PairTerms t = c.t;
    if (have_cl) {
      vertexCentreline(c.v, im.cl[0]);
      addCentrelines(t, cv, vertexView(c.v, &im.cl[0]));
      if (!(t.h_cl < ep.eps_cl)) continue;
    }
    const double w = t.weight(ep);
    if (w < best_w) {
      best_w = w;
      best_t = t;
      res.source_vertex = c.v;
    }
  }
  if (res.source_vertex != kNoVertex) {
    res.source_method =
        best_t.f_ee < ep.eps_min ? SourceMethod::kCoincident : SourceMethod::kCriteria8;
  } else if (options.allow_source_fallback) {
    im.tip_index->nearest(p_BCur.data(), options.source_fallback_radius,
                          options.source_fallback_count, im.found);
    std::sort(im.found.begin(), im.found.end());
    for (std::uint32_t v : im.found) {
      PairTerms t = pairTerms(dims, cv, vertexView(v, nullptr));
      if (!(t.lowerWeight(ep) < best_w)) continue;
      if (have_cl) {
        vertexCentreline(v, im.cl[0]);
        addCentrelines(t, cv, vertexView(v, &im.cl[0]));
      }
      const double w = t.weight(ep);
      if (w < best_w) {
        best_w = w;
        best_t = t;
        res.source_vertex = v;
      }
    }
    if (res.source_vertex != kNoVertex) res.source_method = SourceMethod::kNearestFallback;
  }
  res.times.source_s = core::secondsSince(t_start);
  if (res.source_vertex == kNoVertex) {
    res.status = PlanStatus::kNoSource;
    return false;
  }
  res.source_weight = best_w;
  res.source_f_ee = best_t.f_ee;
  src = res.source_vertex;
  return true;
}

bool Planner::Query::targets(const Eigen::Vector3d& p_WTarget) {
  // --- Candidates and the target set V^T (10).
  const auto t_targets = Clock::now();
  const Eigen::Vector3d p_BT = X_WB.inverse() * p_WTarget;
  im.tip_index->radius(p_BT.data(), options.target_radius, im.found);
  res.candidates = im.found.size();
  std::vector<std::pair<double, std::uint32_t>> near;
  near.reserve(im.found.size());
  for (std::uint32_t v : im.found) {
    if (component[v] == component[src]) near.emplace_back((r.tip(v) - p_BT).norm(), v);
  }
  std::sort(near.begin(), near.end());
  if (options.max_target_candidates > 0 &&
      near.size() > static_cast<std::size_t>(options.max_target_candidates)) {
    near.resize(static_cast<std::size_t>(options.max_target_candidates));
  }
  res.reachable_candidates = near.size();
  if (res.candidates == 0 || near.empty()) {
    res.status = res.candidates == 0 ? PlanStatus::kNoCandidates : PlanStatus::kNotConnected;
    res.times.targets_s = core::secondsSince(t_targets);
    return false;
  }
  const std::size_t nc = near.size();
  if (have_cl) {
    if (im.cl.size() < nc) im.cl.resize(nc);
    for (std::size_t i = 0; i < nc; ++i) vertexCentreline(near[i].second, im.cl[i]);
  }
  auto candView = [&](std::size_t i) {
    return vertexView(near[i].second, have_cl ? &im.cl[i] : nullptr);
  };
  const std::size_t want = std::min(nc, static_cast<std::size_t>(std::max(1, options.max_targets)));
  std::vector<double> summed(nc, 0.0);
  std::vector<char> chosen(nc, 0);
  std::size_t pick = 0;  // the candidate nearest p^T
  while (true) {
    chosen[pick] = 1;
    res.targets.push_back(near[pick].second);
    if (res.targets.size() >= want) break;
    const ConfigView pv = candView(pick);
    std::size_t next = nc;
    for (std::size_t i = 0; i < nc; ++i) {
      if (chosen[i]) continue;
      const ConfigView iv = candView(i);
      PairTerms t = pairTerms(dims, pv, iv);
      addCentrelines(t, pv, iv);
      summed[i] += t.weight(ep);
      if (next == nc || summed[i] > summed[next]) next = i;  // ties: the nearer to p^T
    }
    pick = next;
  }
  res.times.targets_s = core::secondsSince(t_targets);
  return true;
}

bool Planner::Query::search() {
  // --- A* (parallel per target, or one multi-goal search).
  const auto t_search = Clock::now();
  const GraphView g = planner.graph();
  SearchOptions so;
  so.weight = options.heuristic_weight;
  so.heuristic = options.heuristic;
  so.active_landmarks = options.active_landmarks;
  std::atomic<double> bound{std::numeric_limits<double>::infinity()};
  if (options.share_bound && so.weight == 1.0) so.bound = &bound;
  // The searches run in search ids (SearchGraph); the result is mapped back.
  const std::uint32_t src_s = im.graph->searchId(src);
  std::vector<std::uint32_t> targets_s(res.targets.size());
  for (std::size_t i = 0; i < targets_s.size(); ++i)
    targets_s[i] = im.graph->searchId(res.targets[i]);
  std::vector<SearchResult> results;
  if (options.mode == SearchMode::kMultiTarget) {
    results.push_back(astar(g, im.pool->data(0), src_s, targets_s.data(), targets_s.size(), so));
  } else {
    results.resize(targets_s.size());
    im.pool->run(targets_s.size(), [&](std::size_t task, int thread) {
      results[task] = astar(g, im.pool->data(thread), src_s, &targets_s[task], 1, so);
    });
  }
  std::size_t win = results.size();
  for (std::size_t i = 0; i < results.size(); ++i) {
    res.expanded += results[i].expanded;
    if (results[i].status != SearchResult::Status::kFound) continue;
    if (win == results.size() || results[i].cost < results[win].cost) win = i;
  }
  res.times.search_s = core::secondsSince(t_search);
  if (win == results.size()) {  // cannot happen within one component; never hang or lie
    res.status = PlanStatus::kNotConnected;
    return false;
  }
  res.status = PlanStatus::kFound;
  res.cost = results[win].cost;
  res.target_vertex = im.graph->roadmapId(results[win].goal);
  res.end_vertex = res.target_vertex;
  res.path_vertices = std::move(results[win].path);
  for (std::uint32_t& v : res.path_vertices) v = im.graph->roadmapId(v);
  return true;
}

void Planner::Query::smooth() {
  // --- Smoothing: centripetal Catmull-Rom through the world-frame tips of the path's vertices
  // (smoothControls).
  const auto t_smooth = Clock::now();
  std::vector<Control> ctl;
  ctl.reserve(res.path_vertices.size());
  for (std::size_t k = 0; k < res.path_vertices.size(); ++k) {
    const std::uint32_t v = res.path_vertices[k];
    ctl.push_back({X_WB * Eigen::Vector3d(r.tip(v)), v, static_cast<std::uint32_t>(k),
                   r.phi(v).data(), r.alphaTip(v).data(), r.alphaBase(v).data()});
  }
  smoothControls(options, dims, ctl, res.samples, res.path_length);
  res.times.smooth_s = core::secondsSince(t_smooth);
}

PlanResult Planner::planRaw(const Configuration& cur, const Eigen::Vector3d& p_WTarget) const {
  const auto t_start = Clock::now();
  const roadmap::Dims dims = roadmap_->dims();
  if (cur.phi.size() != dims.num_sections || cur.alpha_base.size() != dims.num_tubes ||
      cur.alpha_tip.size() != dims.num_tubes) {
    throw std::invalid_argument("planner: configuration has the wrong number of joints");
  }
  std::lock_guard<std::mutex> lock(impl_->mu);
  PlanResult res;
  Query q(*this, t_start, res);
  if (q.source(cur) && q.targets(p_WTarget) && q.search()) q.smooth();
  res.query_time_s = core::secondsSince(t_start);
  return res;
}

void Planner::improve(PlanResult& res, roadmap::SampleEvaluator& evaluator) const {
  if (res.status != PlanStatus::kFound || res.path_vertices.size() < 3) return;
  const auto t_improve = Clock::now();
  const roadmap::Roadmap& r = *roadmap_;
  const std::vector<ChainPoint> chain =
      shortcutPath(r, evaluator, strictestThresholds(r), res.path_vertices, options_.shortcut,
                   &res.shortcut, &res.targets);
  if (res.shortcut.improved) {
    res.raw_samples = std::move(res.samples);
    res.raw_path_length = res.path_length;
    // Vertex reduction: a control point where the tip has travelled control_spacing since
    // the last one, and at every roadmap vertex kept; the last point always.
    std::vector<Control> ctl;
    double travelled = 0;
    for (std::size_t k = 0; k < chain.size(); ++k) {
      if (k > 0) travelled += (chain[k].p_BTip - chain[k - 1].p_BTip).norm();
      const bool keep = k == 0 || k + 1 == chain.size() || chain[k].vertex != kNoVertex ||
                        travelled >= options_.control_spacing;
      if (!keep) continue;
      travelled = 0;
      const ChainPoint& c = chain[k];
      ctl.push_back({X_WB_ * c.p_BTip, c.vertex, c.path_index, c.phi.data(), c.alpha_tip.data(),
                     c.alpha_base.data()});
    }
    std::vector<PathSample> improved;
    double improved_length = 0;
    smoothControls(options_, r.dims(), ctl, improved, improved_length);
    // Never longer than the raw guidance curve: otherwise the A* path stays.
    if (improved_length < res.raw_path_length) {
      res.samples = std::move(improved);
      res.path_length = improved_length;
      res.improved = true;
      res.end_vertex = chain.back().vertex;
    } else {
      res.samples = res.raw_samples;
    }
  } else {
    res.raw_path_length = res.path_length;
  }
  res.times.improve_s = core::secondsSince(t_improve);
  res.query_time_s += res.times.improve_s;
}

}  // namespace ctr::planner
