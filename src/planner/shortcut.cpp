#include "ctr/planner/shortcut.h"

#include <algorithm>
#include <cmath>

#include "ctr/core/units.h"
#include "ctr/planner/path_quality.h"
#include "ctr/planner/weight.h"

namespace ctr::planner {

roadmap::AcceptThresholds strictestThresholds(const roadmap::Roadmap& r) {
  roadmap::AcceptThresholds t;
  if (r.stages().empty()) return t;
  t.d_col = -1e300;
  t.d_sta = -1e300;
  for (const auto& s : r.stages()) {
    t.d_col = std::max(t.d_col, s.thresholds.d_col);
    t.d_sta = std::max(t.d_sta, s.thresholds.d_sta);
  }
  return t;
}

double centrelineDisplacement(const std::vector<Eigen::Vector3d>& a,
                              const std::vector<Eigen::Vector3d>& b) {
  if (a.empty() || b.empty()) return 0;
  const std::size_t n = std::max(a.size(), b.size());
  double m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& pa = a[std::min(i, a.size() - 1)];
    const Eigen::Vector3d& pb = b[std::min(i, b.size() - 1)];
    m = std::max(m, (pa - pb).norm());
  }
  return m;
}

namespace {

struct Context {
  const roadmap::Roadmap& r;
  roadmap::SampleEvaluator& ev;
  const roadmap::AcceptThresholds& thr;
  const ShortcutOptions& o;
  ShortcutStats& st;
  roadmap::Dims dims;
  double cl_step;
  /// The probes of the segment being checked (their centre lines' storage reused).
  std::vector<ChainPoint> probes;
  std::vector<double> probe_t;
  /// Where the path may end instead (V^T; null: only where it ends), as chain points once
  /// needed.
  const std::vector<std::uint32_t>* goal_vertices = nullptr;
  std::vector<ChainPoint> goals;
};

/// Evaluates (7) at (phi, alpha_tip); fills p with the record and its centre line.
bool evaluate(Context& c, const double* phi, const double* alpha_tip, ChainPoint& p) {
  ++c.st.evaluations;
  roadmap::VertexRecord rec;
  for (int k = 0; k < c.dims.num_sections; ++k) rec.phi[static_cast<std::size_t>(k)] = phi[k];
  for (int i = 0; i < c.dims.num_tubes; ++i) {
    rec.alpha_tip[static_cast<std::size_t>(i)] = alpha_tip[i];
  }
  if (!c.ev.evaluateWithCentreline(rec.phi.data(), rec.alpha_tip.data(), c.thr, rec, c.cl_step,
                                   p.centreline)) {
    return false;
  }
  p.phi = rec.phi;
  p.alpha_tip = rec.alpha_tip;
  p.alpha_base = rec.alpha_base;
  p.p_BTip = Eigen::Vector3d(rec.tip[0], rec.tip[1], rec.tip[2]);
  p.d_col = rec.d_col;
  p.d_sta = rec.d_sta;
  return true;
}

double weight9(const Context& c, const ChainPoint& a, const ChainPoint& b) {
  ConfigView va, vb;
  va.phi = a.phi.data();
  va.alpha_base = a.alpha_base.data();
  va.tip = a.p_BTip.data();
  va.centreline = &a.centreline;
  vb.phi = b.phi.data();
  vb.alpha_base = b.alpha_base.data();
  vb.tip = b.p_BTip.data();
  vb.centreline = &b.centreline;
  PairTerms t = pairTerms(c.dims, va, vb);
  addCentrelines(t, va, vb);
  return t.weight(c.r.edgeParams());
}

/// Walks the joint-space segment a -> b (phi linear, alpha^T along the shorter way), checking
/// (7) with the adaptive step; on success `out` holds the checked points after a, b last.
bool checkSegment(Context& c, const ChainPoint& a, const ChainPoint& b,
                  std::vector<ChainPoint>& out) {
  out.clear();
  const int ns = c.dims.num_sections, nt = c.dims.num_tubes;
  std::array<double, roadmap::kMaxSections> dphi{};
  std::array<double, roadmap::kMaxTubes> dalpha{};
  double max_phi = 0, max_alpha = 0;
  for (int k = 0; k < ns; ++k) {
    dphi[static_cast<std::size_t>(k)] =
        b.phi[static_cast<std::size_t>(k)] - a.phi[static_cast<std::size_t>(k)];
    max_phi = std::max(max_phi, std::abs(dphi[static_cast<std::size_t>(k)]));
  }
  for (int i = 0; i < nt; ++i) {
    dalpha[static_cast<std::size_t>(i)] = core::wrapPiRound(
        b.alpha_tip[static_cast<std::size_t>(i)] - a.alpha_tip[static_cast<std::size_t>(i)]);
    max_alpha = std::max(max_alpha, std::abs(dalpha[static_cast<std::size_t>(i)]));
  }
  double dt = 1.0;
  if (max_phi > 0) dt = std::min(dt, c.o.first_phi_step / max_phi);
  if (max_alpha > 0) dt = std::min(dt, c.o.first_alpha_step / max_alpha);
  std::array<double, roadmap::kMaxSections> phi{};
  std::array<double, roadmap::kMaxTubes> alpha{};
  auto at = [&](double tn) {
    for (int k = 0; k < ns; ++k) {
      phi[static_cast<std::size_t>(k)] =
          a.phi[static_cast<std::size_t>(k)] + tn * dphi[static_cast<std::size_t>(k)];
    }
    for (int i = 0; i < nt; ++i) {
      alpha[static_cast<std::size_t>(i)] = core::wrapPiRound(
          a.alpha_tip[static_cast<std::size_t>(i)] + tn * dalpha[static_cast<std::size_t>(i)]);
    }
  };
  auto outOfBudget = [&] {
    if (c.st.evaluations < c.o.max_evaluations) return false;
    c.st.budget_exhausted = true;
    return true;
  };
  // Coarse to fine first (as OMPL's DiscreteMotionValidator orders its checks): the midpoint,
  // then the quarters, ... down to probe_levels or to the first step's size. A segment through a
  // forbidden region is given up after a few evaluations instead of after walking up to the
  // region; the probes that pass are points the walk below lands on (not evaluated twice).
  std::size_t np = 0;
  for (int level = 1; level <= std::min(c.o.probe_levels, 6); ++level) {
    const double h = std::ldexp(1.0, -level);
    if (h <= dt) break;
    for (double tp = h; tp < 1.0; tp += 2 * h) {
      if (outOfBudget()) return false;
      if (c.probes.size() <= np) {
        c.probes.resize(np + 1);
        c.probe_t.resize(np + 1);
      }
      at(tp);
      if (!evaluate(c, phi.data(), alpha.data(), c.probes[np])) return false;
      c.probe_t[np++] = tp;
    }
  }
  std::array<std::size_t, 64> order{};  // probe indices by t (at most 2^6 - 1 probes)
  for (std::size_t k = 0; k < np; ++k) order[k] = k;
  std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(np),
            [&](std::size_t x, std::size_t y) { return c.probe_t[x] < c.probe_t[y]; });
  std::size_t pk = 0;  // the next probe ahead of t
  double t = 0;
  const ChainPoint* cur = &a;
  ChainPoint next;
  while (t < 1.0) {
    double tn = std::min(1.0, t + dt);
    const bool on_probe = pk < np && tn >= c.probe_t[order[pk]];
    if (on_probe) {
      tn = c.probe_t[order[pk]];
      next = c.probes[order[pk]];
    } else if (tn == 1.0) {  // b itself: its own joint values (no rounding), already checked
      next = b;
    } else {
      if (outOfBudget()) return false;
      at(tn);
      if (!evaluate(c, phi.data(), alpha.data(), next)) {
        return false;  // a configuration on the segment fails (7): no shortcut
      }
    }
    const double moved = centrelineDisplacement(cur->centreline, next.centreline);
    const double sta_moved = std::abs(next.d_sta - cur->d_sta);
    // The step rule, and the next step's size from it: the body's displacement and d_sta's
    // change taken as proportional to the step (a step controller as an adaptive ODE solver's),
    // aiming at 0.9 of what the rule allows; a rejected step is re-tried smaller.
    const double h = tn - t;
    auto room = [&](const ChainPoint& from) {  // allowed / used, over both rules
      double q = 1e9;
      if (moved > 0) q = std::min(q, c.o.slack_fraction * (from.d_col - c.thr.d_col) / moved);
      if (sta_moved > 0) {
        q = std::min(q, c.o.slack_fraction * (from.d_sta - c.thr.d_sta) / sta_moved);
      }
      return q;
    };
    const bool small = moved <= c.o.slack_fraction * (cur->d_col - c.thr.d_col) &&
                       sta_moved <= c.o.slack_fraction * (cur->d_sta - c.thr.d_sta);
    if (!small) {
      dt = h * std::clamp(0.9 * room(*cur), 0.1, 0.5);
      if (dt < c.o.min_step) return false;
      continue;
    }
    if (on_probe) ++pk;
    next.vertex = tn == 1.0 ? b.vertex : 0xffffffffu;
    next.path_index = a.path_index;
    out.push_back(next);
    cur = &out.back();
    t = tn;
    dt = h * std::clamp(0.9 * room(*cur), 0.2, 2.0);
  }
  return true;
}

double tipLength(const std::vector<ChainPoint>& pts, std::size_t from, std::size_t to) {
  double l = 0;
  for (std::size_t i = from + 1; i <= to; ++i) l += (pts[i].p_BTip - pts[i - 1].p_BTip).norm();
  return l;
}

/// The checked segment's (9) and tip length from a through seg (seg.back() is b).
void segmentTotals(const Context& c, const ChainPoint& a, const std::vector<ChainPoint>& seg,
                   double& cost, double& tip) {
  cost = weight9(c, a, seg.front());
  tip = (seg.front().p_BTip - a.p_BTip).norm();
  for (std::size_t k = 1; k < seg.size(); ++k) {
    cost += weight9(c, seg[k - 1], seg[k]);
    tip += (seg[k].p_BTip - seg[k - 1].p_BTip).norm();
  }
}

/// A loop near the path's end whose own segment failed: the path may end at any goal of V^T,
/// so try the segments from chain[b1] to the goals, cheapest in (9) first, at most
/// loop_goal_attempts; the first that passes (7) and makes the tail shorter in tip length at no
/// higher (9) replaces chain[b1 + 1, n). s, cc: cumulative tip length and (9) along the chain.
bool goalTail(Context& c, std::vector<ChainPoint>& chain, std::size_t b1,
              const std::vector<double>& s, const std::vector<double>& cc,
              std::vector<ChainPoint>& seg) {
  if (!c.goal_vertices || c.o.loop_goal_attempts <= 0) return false;
  if (c.goals.empty()) c.goals = vertexChain(c.r, c.ev, *c.goal_vertices);
  const std::size_t n = chain.size();
  std::vector<std::pair<double, std::size_t>> order;
  for (std::size_t g = 0; g < c.goals.size(); ++g) {
    order.emplace_back(weight9(c, chain[b1], c.goals[g]), g);
  }
  std::sort(order.begin(), order.end());
  int attempts = 0;
  for (const auto& [w, g] : order) {
    if (attempts++ >= c.o.loop_goal_attempts || c.st.budget_exhausted) break;
    ++c.st.tried;
    ChainPoint goal = c.goals[g];
    goal.path_index = chain.back().path_index;
    if (!checkSegment(c, chain[b1], goal, seg)) continue;
    double cost = 0, tip = 0;
    segmentTotals(c, chain[b1], seg, cost, tip);
    if (!(tip < s[n - 1] - s[b1] && cost <= cc[n - 1] - cc[b1])) continue;
    const std::uint32_t from = chain[b1].path_index, end_before = chain.back().vertex;
    for (auto& p : seg) p.path_index = from;
    seg.back().path_index = goal.path_index;
    chain.erase(chain.begin() + static_cast<std::ptrdiff_t>(b1) + 1, chain.end());
    chain.insert(chain.end(), std::make_move_iterator(seg.begin()),
                 std::make_move_iterator(seg.end()));
    ++c.st.taken;
    ++c.st.loops_removed;
    if (chain.back().vertex != end_before) ++c.st.goal_changes;
    c.st.improved = true;
    return true;
  }
  return false;
}

/// Second pass: loops. Where the tip comes back within loop_max_gap of where it was more than
/// loop_min_arc of travel before (a retract-and-return, a knot: what self_approach_mm measures),
/// try the joint-space segment between the two chain points. Kept on the same terms as a
/// shortcut (safe by (7) at the step rule, shorter tip path, (9) not raised); a loop the robot
/// needs (the segment fails (7)) stays. The widest loop first; each start point tried once.
void loopPass(Context& c, std::vector<ChainPoint>& chain) {
  std::vector<Eigen::Vector3d> tips;
  std::vector<double> s, cc;
  std::vector<char> tried;
  std::vector<ChainPoint> seg;
  for (int attempt = 0; attempt < c.o.loop_attempts && !c.st.budget_exhausted; ++attempt) {
    const std::size_t n = chain.size();
    tips.resize(n);
    for (std::size_t k = 0; k < n; ++k) tips[k] = chain[k].p_BTip;
    // Cheap gate first (no loop: the common case costs one pass with skips).
    if (!(selfApproach(tips, c.o.loop_min_arc) < c.o.loop_max_gap)) return;
    s.assign(n, 0.0);
    cc.assign(n, 0.0);
    for (std::size_t k = 1; k < n; ++k) {
      s[k] = s[k - 1] + (tips[k] - tips[k - 1]).norm();
      cc[k] = cc[k - 1] + weight9(c, chain[k - 1], chain[k]);
    }
    if (tried.size() != n) tried.assign(n, 0);
    const LoopPair loop = widestLoop(tips, s, c.o.loop_min_arc, c.o.loop_max_gap, &tried);
    const std::size_t b1 = loop.first, b2 = loop.last;
    if (b1 == n) return;  // none left untried
    tried[b1] = 1;
    ++c.st.tried;
    // The loop's own segment; where it fails or does not pay and the loop ends near the path's
    // end, another goal may (goalTail).
    auto viaGoal = [&] {
      if (s[n - 1] - s[b2] <= c.o.loop_min_arc && goalTail(c, chain, b1, s, cc, seg)) {
        tried.clear();  // indices moved
      }
    };
    if (!checkSegment(c, chain[b1], chain[b2], seg)) {
      viaGoal();
      continue;
    }
    double cost = 0, tip = 0;
    segmentTotals(c, chain[b1], seg, cost, tip);
    if (!(tip < s[b2] - s[b1] && cost <= cc[b2] - cc[b1])) {
      viaGoal();
      continue;
    }
    const std::uint32_t from = chain[b1].path_index, to = chain[b2].path_index;
    for (auto& p : seg) p.path_index = from;
    seg.back().path_index = to;
    chain.erase(chain.begin() + static_cast<std::ptrdiff_t>(b1) + 1,
                chain.begin() + static_cast<std::ptrdiff_t>(b2) + 1);
    chain.insert(chain.begin() + static_cast<std::ptrdiff_t>(b1) + 1,
                 std::make_move_iterator(seg.begin()), std::make_move_iterator(seg.end()));
    ++c.st.taken;
    ++c.st.loops_removed;
    c.st.improved = true;
    tried.clear();  // indices moved
  }
}

}  // namespace

static double chainStep(const roadmap::Roadmap& r) {
  return r.centrelineStep() > 0 ? r.centrelineStep() : 1e-3;
}

std::vector<ChainPoint> vertexChain(const roadmap::Roadmap& r, roadmap::SampleEvaluator& ev,
                                    const std::vector<std::uint32_t>& path) {
  const roadmap::Dims dims = r.dims();
  const double step = chainStep(r);
  std::vector<ChainPoint> verts(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    ChainPoint& p = verts[i];
    const std::uint32_t v = path[i];
    for (int k = 0; k < dims.num_sections; ++k) p.phi[static_cast<std::size_t>(k)] = r.phi(v)[k];
    for (int j = 0; j < dims.num_tubes; ++j) {
      p.alpha_tip[static_cast<std::size_t>(j)] = r.alphaTip(v)[j];
      p.alpha_base[static_cast<std::size_t>(j)] = r.alphaBase(v)[j];
    }
    p.p_BTip = r.tip(v);
    p.d_col = r.dCol(v);
    p.d_sta = r.dSta(v);
    p.vertex = v;
    p.path_index = static_cast<std::uint32_t>(i);
    ev.centreline(p.phi.data(), p.alpha_tip.data(), step, p.centreline);
  }
  return verts;
}

void removeLoops(const roadmap::Roadmap& r, roadmap::SampleEvaluator& ev,
                 const roadmap::AcceptThresholds& thr, std::vector<ChainPoint>& chain,
                 const ShortcutOptions& o, ShortcutStats* stats,
                 const std::vector<std::uint32_t>* goals) {
  ShortcutStats st;
  if (stats) st = *stats;
  Context c{r, ev, thr, o, st, r.dims(), chainStep(r), {}, {}, goals, {}};
  loopPass(c, chain);
  if (stats) *stats = st;
}

std::vector<ChainPoint> shortcutPath(const roadmap::Roadmap& r, roadmap::SampleEvaluator& ev,
                                     const roadmap::AcceptThresholds& thr,
                                     const std::vector<std::uint32_t>& path,
                                     const ShortcutOptions& o, ShortcutStats* stats_out,
                                     const std::vector<std::uint32_t>* goals) {
  ShortcutStats st;
  Context c{r, ev, thr, o, st, r.dims(), chainStep(r), {}, {}, goals, {}};
  // The path's vertices as chain points: their stored joints, tips and (7) values, centre
  // lines recomputed (one shape pass each).
  const std::vector<ChainPoint> verts = vertexChain(r, ev, path);
  std::vector<double> cum_cost(path.size(), 0.0);
  for (std::size_t i = 1; i < path.size(); ++i) {
    cum_cost[i] = cum_cost[i - 1] + weight9(c, verts[i - 1], verts[i]);
  }
  st.cost_before = path.empty() ? 0 : cum_cost.back();
  st.tip_before = path.empty() ? 0 : tipLength(verts, 0, path.size() - 1);
  std::vector<ChainPoint> chain;
  if (!path.empty()) chain.push_back(verts[0]);
  std::vector<ChainPoint> seg;
  std::size_t i = 0;
  const std::size_t last = path.empty() ? 0 : path.size() - 1;
  while (i < last) {
    bool taken = false;
    // Farthest first, then halving the jump: a long shortcut saves the most.
    for (std::size_t j = last; j >= i + 2; j = i + (j - i) / 2) {
      if (st.budget_exhausted) break;
      ++st.tried;
      if (!checkSegment(c, verts[i], verts[j], seg)) {
        if (j == i + 2) break;
        continue;
      }
      double cost = 0, tip = 0;
      segmentTotals(c, verts[i], seg, cost, tip);
      const bool better = tip < tipLength(verts, i, j) && cost <= cum_cost[j] - cum_cost[i];
      if (better) {
        for (auto& p : seg) {
          p.path_index = static_cast<std::uint32_t>(i);
          chain.push_back(std::move(p));
        }
        chain.back().path_index = static_cast<std::uint32_t>(j);
        ++st.taken;
        st.improved = true;
        i = j;
        taken = true;
        break;
      }
      if (j == i + 2) break;
    }
    if (!taken) {
      chain.push_back(verts[i + 1]);
      ++i;
    }
  }
  if (c.o.loop_attempts > 0) loopPass(c, chain);
  st.tip_after = 0;
  st.cost_after = 0;
  for (std::size_t k = 1; k < chain.size(); ++k) {
    st.tip_after += (chain[k].p_BTip - chain[k - 1].p_BTip).norm();
    st.cost_after += weight9(c, chain[k - 1], chain[k]);
  }
  if (stats_out) *stats_out = st;
  return chain;
}

}  // namespace ctr::planner
