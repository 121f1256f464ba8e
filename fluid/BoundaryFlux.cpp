#include "fluid/BoundaryFlux.h"

#include <mpi.h>

#include <string>
#include <vector>

#include "amr/BoxSearch.h"
#include "amr/Error.h"
#include "amr/Loop.h"

namespace valveflow::fluid {

template <int D>
double level_boundary_flux(const amr::LevelData<D>& u, const amr::Geometry<D>& geom, int axis, int side,
                           const amr::BoxList<D>& covered, const FaceRegion<D>& region) {
  if (axis < 0 || axis >= D || side < 0 || side > 1)
    throw Error("level_boundary_flux: axis must be in [0, " + std::to_string(D) + ") and side 0 or 1, got " +
                std::to_string(axis) + ", " + std::to_string(side));
  if (geom.periodic[axis]) throw Error("level_boundary_flux: axis " + std::to_string(axis) + " is periodic");
  if (u.ghost() < 1) throw Error("level_boundary_flux: u needs a ghost layer across the side");
  double area = 1;
  for (int d = 0; d < D; ++d)
    if (d != axis) area *= geom.dx(d);
  const int edge = side == 0 ? geom.domain.lo[axis] : geom.domain.hi[axis];
  const amr::IntVect<D> out = amr::IntVect<D>::unit(axis) * (side == 0 ? -1 : 1);
  // One partial sum per box, added in box order: the same to the last bit on any number of ranks
  // (a boundary model's state, and so state_digest, is made of these fluxes).
  std::vector<double> per_box(static_cast<std::size_t>(u.layout().size()), 0.0);
  const amr::BoxSearch<D> under(covered);
  for (int li = 0; li < u.num_local(); ++li) {
    const amr::CellData<D>& p = u.patch(li);
    double& q = per_box[static_cast<std::size_t>(u.box_index(li))];
    const amr::Box<D>& B = p.box();
    if ((side == 0 ? B.lo[axis] : B.hi[axis]) != edge) continue;
    amr::Box<D> layer = B;
    layer.lo[axis] = layer.hi[axis] = edge;
    amr::for_each_cell(layer, [&](const amr::IntVect<D>& i) {
      if (!covered.empty() && under.find(i) >= 0) return;
      if (region) {
        std::array<double, D> x = geom.center(i);
        x[axis] = side == 0 ? geom.prob_lo[axis] : geom.prob_hi[axis];
        if (!region(x)) return;
      }
      q += 0.5 * (p(i, axis) + p(i + out, axis)) * area;
    });
  }
  MPI_Allreduce(MPI_IN_PLACE, per_box.data(), static_cast<int>(per_box.size()), MPI_DOUBLE, MPI_SUM,
                u.comm().get());  // one rank contributes to each entry: exact
  double q = 0;
  for (double v : per_box) q += v;
  return q;
}

template <int D>
double composite_boundary_flux(const amr::Hierarchy<D>& h, const amr::FieldSet<D>& fields, int u, int axis,
                               int side, const FaceRegion<D>& region) {
  double q = 0;
  for (int l = 0; l < h.num_levels(); ++l) {
    amr::BoxList<D> covered;
    if (l < h.finest_level()) covered = amr::coarsen(h.level(l + 1).layout.boxes(), h.ratio(l + 1));
    q += level_boundary_flux<D>(fields(u, l), h.geometry(l), axis, side, covered, region);
  }
  return q;
}

template double composite_boundary_flux<2>(const amr::Hierarchy<2>&, const amr::FieldSet<2>&, int, int, int,
                                           const FaceRegion<2>&);
template double composite_boundary_flux<3>(const amr::Hierarchy<3>&, const amr::FieldSet<3>&, int, int, int,
                                           const FaceRegion<3>&);
template double level_boundary_flux<2>(const amr::LevelData<2>&, const amr::Geometry<2>&, int, int,
                                       const amr::BoxList<2>&, const FaceRegion<2>&);
template double level_boundary_flux<3>(const amr::LevelData<3>&, const amr::Geometry<3>&, int, int,
                                       const amr::BoxList<3>&, const FaceRegion<3>&);

}  // namespace valveflow::fluid
