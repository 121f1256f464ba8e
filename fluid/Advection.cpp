#include "fluid/Advection.h"

#include <sstream>
#include <string>

#include "amr/Error.h"
#include "amr/Loop.h"
#include "fluid/Ppm.h"

namespace valveflow::fluid {

using amr::Box;
using amr::CellData;
using amr::FaceData;
using amr::IntVect;

namespace {

const char* name(AdvectionScheme s) {
  switch (s) {
    case AdvectionScheme::godunov_xsppm7:
      return "godunov_xsppm7";
    case AdvectionScheme::godunov_ppm:
      return "godunov_ppm";
    case AdvectionScheme::centered:
      return "centered";
    case AdvectionScheme::none:
      return "none";
  }
  return "?";
}

template <int D>
std::string str(const Box<D>& b) {
  std::ostringstream os;
  os << b;
  return os.str();
}

template <int D>
void check_inputs(AdvectionScheme scheme, const CellData<D>& q, const CellData<D>& u,
                  const FaceData<D>& u_adv, const FaceData<D>& q_face) {
  const std::string where = std::string("advection (") + name(scheme) + ") on patch " + str(q.box()) + ": ";
  const int g = advection_ghost_width(scheme);
  if (q.ghost() < g)
    throw Error(where + "q has " + std::to_string(q.ghost()) + " ghost cells, the scheme needs " +
                std::to_string(g) + "; define q with ghost >= " + std::to_string(g) + " and fill them");
  if (!(q_face.box() == q.box()) || q_face[0].ncomp() != q.ncomp())
    throw Error(where + "face states must be defined on the patch box with " + std::to_string(q.ncomp()) +
                " components");
  if (!(u_adv.box() == q.box())) throw Error(where + "u_adv is defined on " + str(u_adv.box()));
  if (scheme == AdvectionScheme::godunov_xsppm7 || scheme == AdvectionScheme::godunov_ppm) {
    if (!(u.box() == q.box()) || u.ncomp() < D || u.ghost() < 1)
      throw Error(where + "the cell velocity must be defined on the patch box with " + std::to_string(D) +
                  " components and at least 1 filled ghost cell");
    if (u_adv[0].ghost() < 1)
      throw Error(where +
                  "u_adv needs a ghost width of at least 1 (transverse corrections read one face "
                  "layer outside the patch)");
  }
}

// Corner transport upwind face states (Colella 1990), (1) the normal predictor: edge values along d traced
// with ν = u_d Δt / Δx_d (docs/numerics.md §7.1 steps 4–5) in every cell of the patch grown by one, for every
// component.
// The traced states of a row of n cells (trace_parabola) into lo and hi, which alias no input.
inline void trace_row(int n, const double* a, const double* left, const double* right, const double* ud,
                      double nu_per_u, double* __restrict lo, double* __restrict hi) {
  for (int i = 0; i < n; ++i) {
    const TracedStates t = trace_parabola(a[i], {left[i], right[i]}, ud[i] * nu_per_u);
    lo[i] = t.lo;
    hi[i] = t.hi;
  }
}

// `edges(a, s, n, left, right, scratch)` gives the edge values of the n cells of a row from a.
template <int D, typename RowEdges>
void godunov_normal(RowEdges edges, const CellData<D>& q, const CellData<D>& u, double dt,
                    const std::array<double, D>& dx, NormalStates<D>& tr) {
  const Box<D> G = q.box().grow(1);
  for (int d = 0; d < D; ++d)
    if (!(tr[d].box() == G) || tr[d].ncomp() != 2 * q.ncomp()) tr[d].define(G, 2 * q.ncomp(), 0);
  const std::size_t len = static_cast<std::size_t>(G.size(0));
  std::vector<double> left(len), right(len);
  std::vector<double> scratch(len);
  for (int c = 0; c < q.ncomp(); ++c)
    for (int d = 0; d < D; ++d) {
      const std::ptrdiff_t s = q.stride(d);
      const double nu_per_u = dt / dx[d];
      const std::ptrdiff_t tc = tr[d].comp_stride();
      amr::for_each_row(G, [&](const IntVect<D>& i0, int n) {
        const double* a = q.data() + q.offset(i0, c);
        const double* ud = u.data() + u.offset(i0, d);
        double* lo = tr[d].data() + tr[d].offset(i0, 2 * c);
        edges(a, s, n, left.data(), right.data(), scratch.data());
        trace_row(n, a, left.data(), right.data(), ud, nu_per_u, lo, lo + tc);
      });
    }
}

// (2) of godunov_upwind on a row of n faces: h = the upwinded state between left and right. The
// output aliases no input, so the loop vectorizes.
inline void upwind_row(int n, const double* left, const double* right, const double* ua,
                       double* __restrict h) {
  for (int i = 0; i < n; ++i) h[i] = upwind(left[i], right[i], ua[i]);
}

// (3) of godunov_upwind on a row of n faces, with the NT = D − 1 transverse axes' face states h[t]
// and velocities v[t] (strides hs, vs across their own axis, hl, vl to the cell left of the face):
// the normal states corrected in the order of the axes, then upwinded. The output aliases no input.
template <int NT>
void corrected_row(int n, const double* left, const double* right, const double* ua,
                   const std::array<const double*, NT>& h, const std::array<const double*, NT>& v,
                   const std::array<std::ptrdiff_t, NT>& hs, const std::array<std::ptrdiff_t, NT>& vs,
                   const std::array<std::ptrdiff_t, NT>& hl, const std::array<std::ptrdiff_t, NT>& vl,
                   const std::array<double, NT>& coef, double* __restrict out) {
  for (int i = 0; i < n; ++i) {
    double qL = left[i], qR = right[i];
    for (int t = 0; t < NT; ++t) {
      const double* hR = h[t] + i;
      const double* vR = v[t] + i;
      const double* hL = hR - hl[t];
      const double* vL = vR - vl[t];
      qL -= coef[t] * 0.5 * (vL[0] + vL[vs[t]]) * (hL[hs[t]] - hL[0]);
      qR -= coef[t] * 0.5 * (vR[0] + vR[vs[t]]) * (hR[hs[t]] - hR[0]);
    }
    out[i] = upwind(qL, qR, ua[i]);
  }
}

// CTU from the normal states: (2) transverse face states upwinded with u_adv, (3) the normal states
// corrected by −(Δt/2) ū_{d'} ∂q/∂x_{d'} for every transverse axis d' and upwinded. In 3D the
// transverse states carry no corner coupling of their own (the 6-solve variant of CTU).
template <int D>
void godunov_upwind(const NormalStates<D>& tr, const FaceData<D>& u_adv, double dt,
                    const std::array<double, D>& dx, FaceData<D>& q_face) {
  const Box<D> B = q_face.box();
  const Box<D> G = B.grow(1);
  std::array<CellData<D>, D> hat;  // transverse face states, faces normal to d of the cells of G
  std::array<Box<D>, D> hat_box;
  for (int d = 0; d < D; ++d) {
    Box<D> h = G;
    h.lo[d] = B.lo[d];
    h.hi[d] = B.hi[d] + 1;
    hat_box[d] = h;
    hat[d].define(h, 1, 0);
  }
  for (int c = 0; c < q_face[0].ncomp(); ++c) {
    // (2) Transverse face states: the Riemann problem between the high state of the cell below and the
    // low state of the cell above, solved by upwinding.
    for (int d = 0; d < D; ++d) {
      const std::ptrdiff_t ts = tr[d].stride(d), tc = tr[d].comp_stride();
      amr::for_each_row(hat_box[d], [&](const IntVect<D>& f0, int n) {
        const double* right = tr[d].data() + tr[d].offset(f0, 2 * c);
        const double* left = right - ts + tc;
        const double* ua = u_adv[d].data() + u_adv[d].offset(f0, 0);
        upwind_row(n, left, right, ua, hat[d].data() + hat[d].offset(f0, 0));
      });
    }
    // (3) Corrected normal states on the faces of the patch, upwinded with u_adv.
    for (int d = 0; d < D; ++d) {
      const std::ptrdiff_t ts = tr[d].stride(d), tc = tr[d].comp_stride();
      amr::for_each_row(B.grow_hi(d, 1), [&](const IntVect<D>& f0, int n) {
        const double* right = tr[d].data() + tr[d].offset(f0, 2 * c);
        const double* left = right - ts + tc;
        const double* ua = u_adv[d].data() + u_adv[d].offset(f0, 0);
        double* out = q_face[d].data() + q_face[d].offset(f0, c);
        // Per transverse axis: face states and velocities at the low face of the cell right of f0.
        constexpr int NT = D - 1;
        std::array<const double*, NT> h, v;
        std::array<std::ptrdiff_t, NT> hs, vs, hl, vl;
        std::array<double, NT> coef;
        int nt = 0;
        for (int e = 0; e < D; ++e) {
          if (e == d) continue;
          h[nt] = hat[e].data() + hat[e].offset(f0, 0);
          v[nt] = u_adv[e].data() + u_adv[e].offset(f0, 0);
          hs[nt] = hat[e].stride(e);
          vs[nt] = u_adv[e].stride(e);
          hl[nt] = hat[e].stride(d);  // the cell left of the face is one step down along d
          vl[nt] = u_adv[e].stride(d);
          coef[nt] = 0.5 * dt / dx[e];
          ++nt;
        }
        corrected_row<NT>(n, left, right, ua, h, v, hs, vs, hl, vl, coef, out);
      });
    }
  }
}

template <int D>
void centered_faces(const CellData<D>& q, FaceData<D>& q_face) {
  for (int c = 0; c < q.ncomp(); ++c)
    for (int d = 0; d < D; ++d) {
      const std::ptrdiff_t s = q.stride(d);
      amr::for_each_row(q.box().grow_hi(d, 1), [&](const IntVect<D>& f0, int n) {
        const double* a = q.data() + q.offset(f0, c);
        double* out = q_face[d].data() + q_face[d].offset(f0, c);
        for (int i = 0; i < n; ++i) out[i] = 0.5 * (a[i - s] + a[i]);
      });
    }
}

}  // namespace

int advection_ghost_width(AdvectionScheme scheme) {
  switch (scheme) {
    case AdvectionScheme::godunov_xsppm7:
      return 4;
    case AdvectionScheme::godunov_ppm:
      return 3;
    case AdvectionScheme::centered:
      return 1;
    case AdvectionScheme::none:
      return 0;
  }
  return 0;
}

template <int D>
void trace_normal_states(AdvectionScheme scheme, const CellData<D>& q, const CellData<D>& u, double dt,
                         const std::array<double, D>& dx, NormalStates<D>& normal) {
  switch (scheme) {
    case AdvectionScheme::godunov_xsppm7:
      godunov_normal<D>(xsppm7_edges_row, q, u, dt, dx, normal);
      break;
    case AdvectionScheme::godunov_ppm:
      godunov_normal<D>(
          [](const double* a, std::ptrdiff_t s, int n, double* left, double* right, double*) {
            for (int i = 0; i < n; ++i) {
              const EdgeValues e = ppm_edges(a + i, s);
              left[i] = e.left;
              right[i] = e.right;
            }
          },
          q, u, dt, dx, normal);
      break;
    default:
      throw Error(std::string("trace_normal_states: the scheme ") + name(scheme) +
                  " has no normal predictor; only the Godunov schemes trace");
  }
}

template <int D>
void upwind_face_states(const NormalStates<D>& normal, const FaceData<D>& u_adv, double dt,
                        const std::array<double, D>& dx, FaceData<D>& q_face) {
  const Box<D> G = q_face.box().grow(1);
  for (int d = 0; d < D; ++d)
    if (!(normal[d].box() == G) || normal[d].ncomp() != 2 * q_face[0].ncomp())
      throw Error("upwind_face_states: face states on " + str(q_face.box()) + " with " +
                  std::to_string(q_face[0].ncomp()) +
                  " components need normal states traced on the same patch, with as many components");
  if (!(u_adv.box() == q_face.box()) || u_adv[0].ghost() < 1)
    throw Error("upwind_face_states: u_adv must be defined on " + str(q_face.box()) +
                " with a ghost width of at least 1 (transverse corrections read one face layer outside)");
  godunov_upwind<D>(normal, u_adv, dt, dx, q_face);
}

template <int D>
void predict_face_states(AdvectionScheme scheme, const CellData<D>& q, const CellData<D>& u,
                         const FaceData<D>& u_adv, double dt, const std::array<double, D>& dx,
                         FaceData<D>& q_face) {
  if (scheme == AdvectionScheme::none) return;
  check_inputs(scheme, q, u, u_adv, q_face);
  if (scheme == AdvectionScheme::centered) {
    centered_faces<D>(q, q_face);
    return;
  }
  NormalStates<D> normal;
  trace_normal_states<D>(scheme, q, u, dt, dx, normal);
  godunov_upwind<D>(normal, u_adv, dt, dx, q_face);
}

template <int D>
void advection_term(AdvectionForm form, const FaceData<D>& u_adv, const FaceData<D>& q_face,
                    const std::array<double, D>& dx, CellData<D>& N) {
  const Box<D> B = N.box();
  if (!(q_face.box() == B) || !(u_adv.box() == B) || q_face[0].ncomp() != N.ncomp())
    throw Error("advection_term: N on " + str(B) + " with " + std::to_string(N.ncomp()) +
                " components needs face states and face velocities on the same box with as many components");
  for (int c = 0; c < N.ncomp(); ++c) {
    N.fill(0.0, B, c, 1);
    for (int d = 0; d < D; ++d) {
      const std::ptrdiff_t qs = q_face[d].stride(d), us = u_adv[d].stride(d);
      const double inv = 1.0 / dx[d];
      amr::for_each_row(B, [&](const IntVect<D>& i0, int n) {
        const double* qf = q_face[d].data() + q_face[d].offset(i0, c);
        const double* ua = u_adv[d].data() + u_adv[d].offset(i0, 0);
        double* out = N.data() + N.offset(i0, c);
        if (form == AdvectionForm::conservative) {
          // ∇·(u q): difference of the face fluxes.
          for (int i = 0; i < n; ++i) out[i] += (ua[i + us] * qf[i + qs] - ua[i] * qf[i]) * inv;
        } else {
          // (u·∇) q with the cell average of the two face velocities.
          for (int i = 0; i < n; ++i) out[i] += 0.5 * (ua[i] + ua[i + us]) * (qf[i + qs] - qf[i]) * inv;
        }
      });
    }
  }
}

template <int D>
void advect(AdvectionScheme scheme, AdvectionForm form, const amr::Level<D>& level,
            const amr::LevelData<D>& q, const amr::LevelData<D>& u, const std::vector<FaceData<D>>& u_adv,
            double dt, amr::LevelData<D>& N) {
  if (scheme == AdvectionScheme::none) {
    N.fill(0.0);
    return;
  }
  if (static_cast<int>(u_adv.size()) != q.num_local() || N.num_local() != q.num_local() ||
      u.num_local() != q.num_local() || N.ncomp() != q.ncomp())
    throw Error("advect: q, u, u_adv and N must be defined on the same boxes (this rank has " +
                std::to_string(q.num_local()) + " patches of q, " + std::to_string(u_adv.size()) +
                " of u_adv), N with as many components as q");
  const std::array<double, D> dx = level.geom.spacing();
  for (int li = 0; li < q.num_local(); ++li) {
    FaceData<D> q_face(q.patch(li).box(), q.ncomp(), 0);
    predict_face_states<D>(scheme, q.patch(li), u.patch(li), u_adv[li], dt, dx, q_face);
    advection_term<D>(form, u_adv[li], q_face, dx, N.patch(li));
  }
}

#define VALVEFLOW_INSTANTIATE(D)                                                                          \
  template void trace_normal_states<D>(AdvectionScheme, const CellData<D>&, const CellData<D>&, double,   \
                                       const std::array<double, D>&, NormalStates<D>&);                   \
  template void upwind_face_states<D>(const NormalStates<D>&, const FaceData<D>&, double,                 \
                                      const std::array<double, D>&, FaceData<D>&);                        \
  template void predict_face_states<D>(AdvectionScheme, const CellData<D>&, const CellData<D>&,           \
                                       const FaceData<D>&, double, const std::array<double, D>&,          \
                                       FaceData<D>&);                                                     \
  template void advection_term<D>(AdvectionForm, const FaceData<D>&, const FaceData<D>&,                  \
                                  const std::array<double, D>&, CellData<D>&);                            \
  template void advect<D>(AdvectionScheme, AdvectionForm, const amr::Level<D>&, const amr::LevelData<D>&, \
                          const amr::LevelData<D>&, const std::vector<FaceData<D>>&, double,              \
                          amr::LevelData<D>&);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::fluid
