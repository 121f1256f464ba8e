#include "fluid/CompositeFAC.h"

#include <algorithm>

#include "amr/Error.h"
#include "amr/Transfer.h"

namespace valveflow::fluid {

template <int D>
CompositeFAC<D>::CompositeFAC(const amr::Hierarchy<D>& h, double alpha, double beta, const ScalarBc<D>& bc,
                              double time, std::vector<Row> rows, bool singular, int ratio4_passes,
                              int ratio2_pfmg_levels, bool coarse_fine_rows, bool symmetric)
    : h_(&h),
      rows_(std::move(rows)),
      singular_(singular),
      ratio4_passes_(ratio4_passes),
      symmetric_(symmetric) {
  if (ratio4_passes < 1) throw Error("CompositeFAC: ratio4_passes must be at least 1");
  if (ratio2_pfmg_levels < 0) throw Error("CompositeFAC: ratio2_pfmg_levels must be at least 0");
  // Red–black Gauss–Seidel, no pre- and 3 post-smoothing sweeps per PFMG level (IBAMR's FAC
  // defaults): 10–11 GMRES iterations to 1e-10 on 2 and 3 levels, 2D and 3D, against 13–17 with one
  // Jacobi sweep each way (docs/performance.md, "Composite multigrid").
  PoissonOptions o;
  o.preconditioner = PoissonOptions::Preconditioner::pfmg;
  o.relax_type = 2;
  o.num_pre_relax = 0;
  o.num_post_relax = 3;
  const int nl = h.num_levels();
  for (int l = 0; l < nl; ++l) {
    const amr::Level<D>& L = h.level(l);
    // A level refined by 2: PFMG's relaxation on it alone (one PFMG level), the coarser levels' correction
    // being its coarse grid; refined by 4, the wavelengths between 2h and 8h need its own V-cycle.
    o.pfmg_max_levels = l > 0 && h.ratio(l) == 2 ? ratio2_pfmg_levels : 0;
    o.coarse_fine_ratio = l > 0 && coarse_fine_rows ? h.ratio(l) : 0;
    level_.push_back(std::make_unique<CellPoisson<D>>(L, alpha, beta, bc, o, time));
    r_.emplace_back(L.layout, L.owners, 1, 0, L.comm);
    p_.emplace_back(L.layout, L.owners, 1, 0, L.comm);
    covers_domain_.push_back(L.num_cells() == L.geom.domain.num_cells());
  }
  res_.resize(rows_.size());
  first_.assign(nl + 1, rows_.size());
  for (std::size_t n = 0; n < rows_.size(); ++n) {
    const Row& w = rows_[n];
    if (n > 0 && rows_[n - 1].level > w.level) throw Error("CompositeFAC: the rows must be in level order");
    first_[w.level] = std::min(first_[w.level], n);
    rcell_.push_back(&r_[w.level].patch(w.li)(w.cell));
    pcell_.push_back(&p_[w.level].patch(w.li)(w.cell));
    inv_vol_.push_back(1.0 / h.level(w.level).geom.cell_volume());
  }
  for (int l = nl - 1; l >= 0; --l) first_[l] = std::min(first_[l], first_[l + 1]);
  first_run_.assign(nl + 1, 0);
  for (std::size_t n = 0; n < rows_.size(); ++n) {
    const Run* last = runs_.empty() ? nullptr : &runs_.back();
    const bool joins = last && rows_[last->n0].level == rows_[n].level &&
                       rcell_[n] == rcell_[last->n0] + last->len && pcell_[n] == pcell_[last->n0] + last->len;
    if (joins)
      ++runs_.back().len;
    else
      runs_.push_back({n, 1});
  }
  for (int l = nl; l >= 0; --l) {
    first_run_[l] = runs_.size();
    for (std::size_t q = 0; q < runs_.size(); ++q)
      if (runs_[q].n0 >= first_[l]) {
        first_run_[l] = q;
        break;
      }
  }
}

template <int D>
CompositeFAC<D>::~CompositeFAC() = default;

template <int D>
void CompositeFAC<D>::correct(int k, const double* res, double* e) {
  const amr::Hierarchy<D>& h = *h_;
  const int L = h.finest_level();
  // Restriction: the unscaled residual of every uncovered cell of levels k..L, then the covered cells
  // from the finer level's average, finest first.
  for (std::size_t q = first_run_[k]; q < runs_.size(); ++q) {
    const Run& w = runs_[q];
    double* r = rcell_[w.n0];
    const double* b = res + w.n0;
    const double iv = inv_vol_[w.n0];
    for (std::size_t j = 0; j < w.len; ++j) r[j] = b[j] * iv;
  }
  for (int l = L; l > k; --l) amr::average_down(r_[l], h.level(l), r_[l - 1], h.level(l - 1), 0, 1);
  if (singular_ && covers_domain_[k]) {
    // Only the part in the range can be corrected; the constant is left to the Krylov method.
    const double mean = r_[k].sum(0) / static_cast<double>(h.level(k).num_cells());
    for (int li = 0; li < r_[k].num_local(); ++li)
      amr::for_each_cell(r_[k].patch(li).box(),
                         [&](const amr::IntVect<D>& i) { r_[k].patch(li)(i) -= mean; });
  }
  level_[k]->vcycle(r_[k], p_[k]);
  // Prolongation: level k's correction as it is, interpolated to the finer levels (conservative
  // quadratic: 15 instead of 16–17 iterations with ratio 4, 8 instead of 9 with ratio 2).
  for (int l = k + 1; l <= L; ++l)
    amr::interpolate_from_coarse(p_[l - 1], h.level(l - 1), p_[l], h.level(l), 0, 1,
                                 amr::RefineLimiter::quadratic);
  for (std::size_t q = first_run_[k]; q < runs_.size(); ++q) {
    const Run& w = runs_[q];
    const double* p = pcell_[w.n0];
    double* out = e + w.n0;
    for (std::size_t j = 0; j < w.len; ++j) out[j] += p[j];
  }
}

template <int D>
void CompositeFAC<D>::apply(const double* b, double* e, const Residual& residual) {
  const int L = h_->finest_level();
  std::fill(e, e + rows_.size(), 0.0);
  correct(0, b, e);
  for (int k = 1; k <= L; ++k)
    for (int pass = 0; pass < (h_->ratio(k) == 4 ? ratio4_passes_ : 1); ++pass) {
      residual(e, res_.data(), first_[k]);
      correct(k, res_.data(), e);
    }
  if (symmetric_)
    for (int k = L - 1; k >= 1; --k) {
      residual(e, res_.data(), first_[k]);
      correct(k, res_.data(), e);
    }
}

template class CompositeFAC<2>;
template class CompositeFAC<3>;

}  // namespace valveflow::fluid
