#pragma once
// Private: the discretised tip-to-base pass, templated on the scalar so that the same code runs
// in double (fast path, with the variational equations) and in forward-mode automatic
// differentiation (Eigen's AutoDiffScalar, for the tip Jacobians of jacobian.cpp).
//
// Discretisation (SPEC 1.2): the arc is cut at every curvature switch (tube ends, starts of curved
// parts), so the sharp steps are exact; each piece is split into ceil(len / eps_Arc) equal steps.
// Torsion psi'' = f(psi) is integrated with the Stormer-Verlet (leapfrog) scheme, one force
// evaluation per step, second order, symplectic; the variational equations are its exact
// derivative, so J_TB is the derivative of the discrete alpha^B. The shape takes the exact
// circular-arc step for the curvature averaged over the step's two nodes, so a single tube (or
// any piece of constant curvature) is reproduced exactly and the scheme is second order.

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include <Eigen/Core>

#include "ctr/core/limits.h"
#include "ctr/kinematics/robot_model.h"

namespace ctr::kinematics::detail {

/// The tube capacity of the passes' fixed-size scratch: core's (RobotModel refuses more).
constexpr int kMaxTubes = core::kMaxTubes;

inline double value(double x) { return x; }
template <class T>
inline double value(const T& x) {
  return x.value();
}

/// sin and cos of a small angle: Taylor polynomials (exact to ~1e-16 for |d| < 0.25), written
/// with reciprocal constants (a division costs ~15 cycles, and the compiler may not rewrite
/// x / 6.0 as x * (1/6.0) without -ffast-math).
template <class T>
inline void sinCos(const T& d, T& s, T& c) {
  if (std::abs(value(d)) < 0.25) {
    const T d2 = d * d;
    s = d * (1.0 - d2 * (1.0 / 6) *
                       (1.0 - d2 * (1.0 / 20) *
                                  (1.0 - d2 * (1.0 / 42) *
                                             (1.0 - d2 * (1.0 / 72) * (1.0 - d2 * (1.0 / 110))))));
    c = 1.0 -
        d2 * 0.5 *
            (1.0 - d2 * (1.0 / 12) *
                       (1.0 - d2 * (1.0 / 30) * (1.0 - d2 * (1.0 / 56) * (1.0 - d2 * (1.0 / 90)))));
  } else {
    using std::cos;
    using std::sin;
    s = sin(d);
    c = cos(d);
  }
}

/// sin(theta)/theta and (1 - cos theta)/theta^2 from t = theta^2.
template <class T>
inline void arcCoefficients(const T& t, T& sinc, T& a) {
  if (value(t) < 0.09) {
    sinc =
        1.0 -
        t * (1.0 / 6) *
            (1.0 - t * (1.0 / 20) *
                       (1.0 - t * (1.0 / 42) * (1.0 - t * (1.0 / 72) * (1.0 - t * (1.0 / 110)))));
    a = 0.5 * (1.0 - t * (1.0 / 12) *
                         (1.0 - t * (1.0 / 30) *
                                    (1.0 - t * (1.0 / 56) *
                                               (1.0 - t * (1.0 / 90) * (1.0 - t * (1.0 / 132))))));
  } else {
    using std::cos;
    using std::sin;
    using std::sqrt;
    const T th = sqrt(t);
    sinc = sin(th) / th;
    a = (1.0 - cos(th)) / t;
  }
}

/// One piece between curvature switches, in tip-to-base order.
struct Piece {
  int present;  // tubes 0..present-1 are present
  int steps;
  std::array<bool, kMaxTubes> curved;
};

/// Breakpoints (descending) and pieces for the given distal-end positions. Returns the number
/// of pieces; hi/lo hold each piece's arc-length ends (as values). Never allocates.
template <class T>
int buildPieces(const RobotModel& model, const T* s_end, double arc_step, T* hi, T* lo,
                Piece* pieces, int max_pieces) {
  const int n = model.numTubes();
  // Candidate breakpoints: tube ends and curved-part starts that lie in (0, s_max].
  std::array<T, 2 * kMaxTubes + 1> b;
  int nb = 0;
  for (int i = 0; i < n; ++i) {
    b[nb++] = s_end[i];
    const T cs = s_end[i] - model.tube(i).curved_length;
    if (value(cs) > 0) b[nb++] = cs;
  }
  b[nb++] = T(0.0);
  std::sort(b.begin(), b.begin() + nb, [](const T& x, const T& y) { return value(x) > value(y); });
  int np = 0;
  for (int k = 0; k + 1 < nb; ++k) {
    const double len = value(b[k]) - value(b[k + 1]);
    if (len <= 1e-12) continue;
    if (value(b[k + 1]) < 0) break;
    const double mid = 0.5 * (value(b[k]) + value(b[k + 1]));
    Piece& p = pieces[np];
    p.present = 0;
    for (int i = 0; i < n; ++i) {
      if (value(s_end[i]) >= mid) {
        p.present = i + 1;
        p.curved[i] =
            model.tube(i).kappa != 0 && mid >= value(s_end[i]) - model.tube(i).curved_length;
      } else {
        p.curved[i] = false;
      }
    }
    p.steps = std::max(1, static_cast<int>(std::ceil(len / arc_step - 1e-9)));
    hi[np] = b[k];
    lo[np] = b[k + 1];
    if (++np == max_pieces) break;
  }
  return np;
}

}  // namespace ctr::kinematics::detail

namespace ctr::kinematics::detail {

/// Storage the pass writes its steps into (tip-to-base order).
template <class T>
struct StepArrays {
  T* len;
  T* ux;
  T* uy;
  double* radius;
  int stride;    // elements between consecutive steps of one field
  int capacity;  // most steps
};

/// Variational state (double path only): X = d psi / d alpha^T, Y = d m / d alpha^T.
struct Variations {
  double X[kMaxTubes][kMaxTubes];
  double Y[kMaxTubes][kMaxTubes];
};

/// The torsion state just before tube `tube` joins the pass (walking from the tip). Everything
/// distal of that tube's end depends only on the tubes inside it, so a sweep that changes that
/// tube's tip angle alone (the stability sweep of pair (tube, tube + 1)) computes this prefix
/// once and resumes every pass from it: the same operations on the same values as a whole pass.
template <class T>
struct PassPrefix {
  int tube = -1;    ///< the tube whose joining ends the prefix
  int piece = 0;    ///< piece at which to resume
  int present = 0;  ///< tubes joined so far
  int steps = 0;    ///< steps taken so far
  std::array<T, kMaxTubes> psi{}, m{}, c{}, s{};
  // The pieces (they depend on s_end alone) and cos, sin of the tubes joining after `tube`
  // (their tip angles do not change along the sweep): computed once, not per pass.
  int num_pieces = 0;
  std::array<T, 2 * kMaxTubes + 1> hi, lo;
  std::array<Piece, 2 * kMaxTubes + 1> pieces;
  std::array<T, kMaxTubes> c_join, s_join;
};

/// The torsion pass from the most distal tip to s = 0. Writes alpha_base (numTubes) and the
/// steps; with var != nullptr also J_TB (row-major numTubes^2). Returns the number of steps, or
/// -1 if the step arrays are too small.
///
/// Only the tubes curved in a piece carry torsional load there: the others keep m constant and
/// their psi moves linearly, so their sin/cos are not propagated (a tube's curved part is distal,
/// so once straight, going towards the base, it stays straight).
///
/// The variations are carried only from the first curved tube on: a straight tube inside every
/// curved one (the default robot's tube 0) never loads the others, so its column of J_TB is e_j
/// exactly and its row keeps Y = 0. With var_column >= 0 only that column is carried (the other
/// columns of J_TB are NaN). Each carried entry takes exactly the operations it took when every
/// column was carried, so the values are the same to the bit.
template <class T>
int torsionPass(const RobotModel& model, const T* s_end, const T* alpha_tip, double arc_step,
                T* alpha_base, StepArrays<T> out, Variations* var, double* J_TB,
                double* psi_nodes = nullptr, int var_column = -1,
                PassPrefix<T>* prefix_out = nullptr, const PassPrefix<T>* prefix_in = nullptr) {
  const int n = model.numTubes();
  // A prefix carries no variations and no node angles: resuming is for one-column (the resumed
  // tube's, which is zero before it joins) or no-Jacobian passes without twist output.
  if ((prefix_out || prefix_in) && (psi_nodes || (var && var_column < 0))) return -1;
  if (prefix_in && var && var_column != prefix_in->tube) return -1;
  // Carried columns [c_lo, c_hi) and rows [r_lo, present): from the first curved tube on (a
  // straight tube inside it keeps X = e_j, Y = 0), or the one requested column. Contiguous
  // ranges keep the loops direct.
  int first_curved = n;
  for (int i = n - 1; i >= 0; --i)
    if (model.tube(i).kappa != 0) first_curved = i;
  const int c_lo = var_column >= 0 ? var_column : first_curved;
  const int r_lo = first_curved;
  int c_hi = c_lo;  // end of the carried columns present so far
  std::array<T, kMaxTubes> psi, m, c, s, f;
  std::array<double, kMaxTubes> k, kk, inv_gj;  // k_i, k_i kappa_i, 1/GJ_i
  for (int i = 0; i < n; ++i) {
    k[i] = model.tube(i).bending_stiffness;
    kk[i] = k[i] * model.tube(i).kappa;
    inv_gj[i] = 1.0 / model.tube(i).torsional_stiffness;
  }
  std::array<T, 2 * kMaxTubes + 1> hi_buf, lo_buf;
  std::array<Piece, 2 * kMaxTubes + 1> pieces_buf;
  const T* hi = hi_buf.data();
  const T* lo = lo_buf.data();
  const Piece* pieces = pieces_buf.data();
  int np;
  if (prefix_in) {
    hi = prefix_in->hi.data();
    lo = prefix_in->lo.data();
    pieces = prefix_in->pieces.data();
    np = prefix_in->num_pieces;
  } else {
    np = buildPieces(model, s_end, arc_step, hi_buf.data(), lo_buf.data(), pieces_buf.data(),
                     static_cast<int>(pieces_buf.size()));
  }
  int present = 0;
  int ns = 0;
  std::array<int, kMaxTubes> cur;   // indices of the tubes curved in this piece
  std::array<double, kMaxTubes> a;  // their k_i kappa_i
  int nc = 0;
  T ux(0.0), uy(0.0);
  double inv_k = 0;

  auto join = [&](int i) {
    psi[i] = alpha_tip[i];
    m[i] = T(0.0);
    using std::cos;
    using std::sin;
    if (prefix_in && i > prefix_in->tube) {
      c[i] = prefix_in->c_join[i];
      s[i] = prefix_in->s_join[i];
    } else {
      c[i] = cos(psi[i]);
      s[i] = sin(psi[i]);
    }
    if (var) {
      for (int j = 0; j < n; ++j) {
        var->X[i][j] = (i == j) ? 1.0 : 0.0;
        var->Y[i][j] = 0.0;
      }
    }
  };
  auto savePsi = [&](int node) {
    for (int i = 0; i < n; ++i)
      psi_nodes[node * n + i] = i < present ? value(psi[i]) : value(alpha_tip[i]);
  };
  // Curvature of the centre line and the torsional load m' = f of the curved tubes.
  auto force = [&]() {
    T sx(0.0), sy(0.0);
    for (int q = 0; q < nc; ++q) {
      sx += a[q] * c[cur[q]];
      sy += a[q] * s[cur[q]];
    }
    ux = sx * inv_k;
    uy = sy * inv_k;
    for (int q = 0; q < nc; ++q) {
      const int i = cur[q];
      f[i] = a[q] * (ux * s[i] - uy * c[i]);
    }
  };
  // Y += w Jf X. Jf = d f / d psi is symmetric and lives on the curved tubes only:
  // Jf_ii = a_i (ux c_i + uy s_i) - a_i^2 / K, Jf_ij = -a_i a_j cos(psi_i - psi_j) / K.
  auto addJfX = [&](double w) {
    const double uxv = value(ux), uyv = value(uy);
    for (int q = 0; q < nc; ++q) {
      const int i = cur[q];
      const double ci = value(c[i]), si = value(s[i]);
      double row[kMaxTubes];
      for (int r = 0; r < nc; ++r) {
        const int j = cur[r];
        row[r] = (r == q) ? a[q] * (uxv * ci + uyv * si) - a[q] * a[q] * inv_k
                          : -a[q] * a[r] * inv_k * (ci * value(c[j]) + si * value(s[j]));
        row[r] *= w;
      }
      for (int col = c_lo; col < c_hi; ++col) {
        double acc = 0;
        for (int r = 0; r < nc; ++r) acc += row[r] * var->X[cur[r]][col];
        var->Y[i][col] += acc;
      }
    }
  };

  int p_first = 0;
  if (prefix_in) {
    p_first = prefix_in->piece;
    present = prefix_in->present;
    ns = prefix_in->steps;
    psi = prefix_in->psi;
    m = prefix_in->m;
    c = prefix_in->c;
    s = prefix_in->s;
    if (var) {
      for (int i = 0; i < present; ++i) var->X[i][var_column] = var->Y[i][var_column] = 0.0;
    }
  }
  auto storePrefix = [&](int p) {
    using std::cos;
    using std::sin;
    prefix_out->num_pieces = np;
    for (int q = 0; q < np; ++q) {
      prefix_out->hi[q] = hi[q];
      prefix_out->lo[q] = lo[q];
      prefix_out->pieces[q] = pieces[q];
    }
    for (int i = prefix_out->tube + 1; i < n; ++i) {
      prefix_out->c_join[i] = cos(alpha_tip[i]);
      prefix_out->s_join[i] = sin(alpha_tip[i]);
    }
    prefix_out->piece = p;
    prefix_out->present = present;
    prefix_out->steps = ns;
    prefix_out->psi = psi;
    prefix_out->m = m;
    prefix_out->c = c;
    prefix_out->s = s;
  };
  for (int p = p_first; p < np; ++p) {
    const Piece& pc = pieces[p];
    if (prefix_out && pc.present > prefix_out->tube) {
      storePrefix(p);
      return ns;
    }
    for (int i = present; i < pc.present; ++i) join(i);
    present = pc.present;
    c_hi = var_column >= 0 ? (present > var_column ? var_column + 1 : var_column) : present;
    if (psi_nodes && p == 0) savePsi(0);
    double ksum = 0;
    nc = 0;
    for (int i = 0; i < present; ++i) {
      ksum += k[i];
      if (pc.curved[i] && kk[i] != 0) {
        cur[nc] = i;
        a[nc++] = kk[i];
      }
    }
    inv_k = 1.0 / ksum;
    const T h = (lo[p] - hi[p]) / static_cast<double>(pc.steps);  // negative
    const T hh = 0.5 * h;
    const double hv = value(h);
    const double outer_r = model.tube(present - 1).outer_radius;
    force();
    T ux0 = ux, uy0 = uy;
    if (ns + pc.steps > out.capacity) return -1;
    for (int st = 0; st < pc.steps; ++st) {
      // Stormer-Verlet, kick-drift-kick.
      for (int q = 0; q < nc; ++q) m[cur[q]] += hh * f[cur[q]];
      if (var) addJfX(0.5 * hv);
      for (int i = 0; i < present; ++i) psi[i] += h * m[i] * inv_gj[i];
      for (int q = 0; q < nc; ++q) {
        const int i = cur[q];
        const T d = h * m[i] * inv_gj[i];
        T sd, cd;
        sinCos(d, sd, cd);
        const T cn = c[i] * cd - s[i] * sd;
        s[i] = s[i] * cd + c[i] * sd;
        c[i] = cn;
      }
      if (var) {
        for (int i = r_lo; i < present; ++i) {
          const double g = hv * inv_gj[i];
          for (int col = c_lo; col < c_hi; ++col) var->X[i][col] += g * var->Y[i][col];
        }
      }
      force();
      for (int q = 0; q < nc; ++q) m[cur[q]] += hh * f[cur[q]];
      if (var) addJfX(0.5 * hv);
      const int o = ns * out.stride;
      out.len[o] = -h;
      out.ux[o] = 0.5 * (ux0 + ux);
      out.uy[o] = 0.5 * (uy0 + uy);
      // Both nodes of a step get the piece's outer radius: at a piece's distal switch fewer
      // tubes may be present, and the larger radius is the conservative choice there.
      out.radius[o] = outer_r;
      ux0 = ux;
      uy0 = uy;
      ++ns;
      if (psi_nodes) savePsi(ns);  // node ns in tip-to-base order (node 0 is the most distal)
    }
  }
  if (prefix_out) {  // the tube ends at the base plane: the prefix is the whole pass
    storePrefix(np);
    return ns;
  }
  for (int i = present; i < n; ++i) join(i);  // tubes ending exactly at the base plane
  // Transmission: alpha^B = psi(0) - L_t psi'(0), L_t = length - s_end (0 without one).
  for (int i = 0; i < n; ++i) {
    const T lt = model.transmissionLength(i, s_end[i]);
    alpha_base[i] = psi[i] - lt * m[i] * inv_gj[i];
  }
  if (var && J_TB) {
    for (int i = 0; i < n; ++i) {
      const double lt = model.transmissionLength(i, value(s_end[i]));
      for (int j = 0; j < n; ++j) J_TB[i * n + j] = var->X[i][j] - lt * inv_gj[i] * var->Y[i][j];
    }
    if (var_column >= 0) {
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
          if (j != var_column) J_TB[i * n + j] = std::numeric_limits<double>::quiet_NaN();
    }
  }
  return ns;
}

/// Integrates the shape from s = 0 outwards over the steps (given in tip-to-base order).
/// node(k, s, R, p) is called for every node k = 0..ns (k = 0 is the base). R is row-major 3x3.
template <class T, class NodeFn>
void shapePass(const StepArrays<T>& st, int ns, T* R, T* p, NodeFn&& node) {
  for (int i = 0; i < 9; ++i) R[i] = T((i % 4 == 0) ? 1.0 : 0.0);
  p[0] = p[1] = p[2] = T(0.0);
  T s_arc(0.0);
  node(0, s_arc, R, p);
  for (int k = ns - 1, idx = 1; k >= 0; --k, ++idx) {
    const int o = k * st.stride;
    const T h = st.len[o];
    const T wx = h * st.ux[o], wy = h * st.uy[o];
    const T t = wx * wx + wy * wy;
    T sinc, a;
    arcCoefficients(t, sinc, a);
    // Local displacement d = h (a wy, -a wx, sinc); rotation E = I + sinc [w]x + a [w]x^2.
    const T dx = h * a * wy, dy = -h * a * wx, dz = h * sinc;
    // [w]x with w = (wx, wy, 0): [[0,0,wy],[0,0,-wx],[-wy,wx,0]];
    // [w]x^2 = w w^T - t I.
    const T e00 = 1.0 + a * (wx * wx - t), e01 = a * wx * wy, e02 = sinc * wy;
    const T e10 = a * wx * wy, e11 = 1.0 + a * (wy * wy - t), e12 = -sinc * wx;
    const T e20 = -sinc * wy, e21 = sinc * wx, e22 = 1.0 - a * t;
    for (int r = 0; r < 3; ++r) {
      const T r0 = R[3 * r], r1 = R[3 * r + 1], r2 = R[3 * r + 2];
      p[r] += r0 * dx + r1 * dy + r2 * dz;
      R[3 * r] = r0 * e00 + r1 * e10 + r2 * e20;
      R[3 * r + 1] = r0 * e01 + r1 * e11 + r2 * e21;
      R[3 * r + 2] = r0 * e02 + r1 * e12 + r2 * e22;
    }
    s_arc += h;
    node(idx, s_arc, R, p);
  }
}

}  // namespace ctr::kinematics::detail
