// CellData<D>: one patch's cell-centred data: ncomp components on a box grown by `ghost` layers,
// stored contiguously, x fastest, one component after another. CellView/ConstCellView are the
// non-owning views that kernels index with. Built with VALVEFLOW_BOUNDS_CHECKS (CMake; on with the
// sanitizers), every CellData access checks its cell and component and throws an Error naming them.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "amr/Box.h"
#include "amr/BoxCopy.h"
#include "amr/Error.h"
#include "amr/Loop.h"

namespace valveflow::amr {

template <int D, typename T>
struct BasicCellView {
  T* p = nullptr;
  IntVect<D> lo;  // index of the first stored cell (the ghost-box lower corner)
  std::array<std::ptrdiff_t, D> stride{};
  std::ptrdiff_t cstride = 0;

  std::ptrdiff_t offset(const IntVect<D>& i) const {
    std::ptrdiff_t o = 0;
    for (int d = 0; d < D; ++d) o += (i[d] - lo[d]) * stride[d];
    return o;
  }
  T& operator()(const IntVect<D>& i, int c = 0) const { return p[offset(i) + c * cstride]; }
};
template <int D>
using CellView = BasicCellView<D, double>;
template <int D>
using ConstCellView = BasicCellView<D, const double>;

template <int D>
class CellData {
 public:
  CellData() = default;
  CellData(const Box<D>& box, int ncomp, int ghost) { define(box, ncomp, ghost); }

  void define(const Box<D>& box, int ncomp, int ghost) {
    if (ncomp < 1)
      throw InputError("CellData: number of components must be at least 1, got " + std::to_string(ncomp));
    if (ghost < 0)
      throw InputError("CellData: ghost width must not be negative, got " + std::to_string(ghost));
    box_ = box;
    ncomp_ = ncomp;
    ghost_ = ghost;
    gbox_ = box.grow(ghost);
    std::ptrdiff_t s = 1;
    for (int d = 0; d < D; ++d) {
      stride_[d] = s;
      s *= gbox_.size(d);
    }
    cstride_ = s;
    data_.assign(static_cast<std::size_t>(s) * ncomp, 0.0);
  }

  const Box<D>& box() const { return box_; }         // valid cells
  const Box<D>& ghost_box() const { return gbox_; }  // valid cells plus ghosts
  int ncomp() const { return ncomp_; }
  int ghost() const { return ghost_; }
  std::size_t size() const { return data_.size(); }
  double* data() { return data_.data(); }
  const double* data() const { return data_.data(); }
  double* comp_data(int c) { return data_.data() + c * cstride_; }
  const double* comp_data(int c) const { return data_.data() + c * cstride_; }
  std::ptrdiff_t stride(int d) const { return stride_[d]; }
  const std::array<std::ptrdiff_t, D>& strides() const { return stride_; }
  std::ptrdiff_t comp_stride() const { return cstride_; }

  std::ptrdiff_t offset(const IntVect<D>& i, int c = 0) const {
#ifdef VALVEFLOW_BOUNDS_CHECK
    if (!gbox_.contains(i) || c < 0 || c >= ncomp_) out_of_range(i, c);
#endif
    std::ptrdiff_t o = c * cstride_;
    for (int d = 0; d < D; ++d) o += (i[d] - gbox_.lo[d]) * stride_[d];
    return o;
  }
  double& operator()(const IntVect<D>& i, int c = 0) { return data_[offset(i, c)]; }
  double operator()(const IntVect<D>& i, int c = 0) const { return data_[offset(i, c)]; }

  CellView<D> view() { return {data_.data(), gbox_.lo, stride_, cstride_}; }
  ConstCellView<D> view() const { return {data_.data(), gbox_.lo, stride_, cstride_}; }
  ConstCellView<D> const_view() const { return view(); }

  void fill(double v) { data_.assign(data_.size(), v); }
  void fill(double v, const Box<D>& region, int c0, int nc) {
    const Box<D> r = region & gbox_;
    for (int c = c0; c < c0 + nc; ++c)
      for_each_row(r, [&](const IntVect<D>& s, int n) {
        double* q = &data_[offset(s, c)];
        for (int i = 0; i < n; ++i) q[i] = v;
      });
  }
  // Copies components [sc, sc+nc) of `src` on `region` (indices of this patch) into [dc, dc+nc)
  // here, reading src at index - shift.
  void copy_from(const CellData& src, const Box<D>& region, int sc, int dc, int nc,
                 const IntVect<D>& shift = IntVect<D>::zero()) {
    if (region.empty()) return;
    const IntVect<D> n = region.sizes();
    for (int c = 0; c < nc; ++c)
      copy_box(data() + offset(region.lo, dc + c), stride_,
               src.data() + src.offset(region.lo - shift, sc + c), src.stride_, n);
  }

 private:
  Box<D> box_;
  Box<D> gbox_;
  int ncomp_ = 0;
  int ghost_ = 0;
  std::array<std::ptrdiff_t, D> stride_{};
  std::ptrdiff_t cstride_ = 0;
  std::vector<double> data_;

  [[noreturn]] void out_of_range(const IntVect<D>& i, int c) const {
    std::string s = "CellData: access to cell (";
    for (int d = 0; d < D; ++d) s += (d ? ", " : "") + std::to_string(i[d]);
    s += "), component " + std::to_string(c) + ", outside the patch's cells (";
    for (int d = 0; d < D; ++d) s += (d ? ", " : "") + std::to_string(gbox_.lo[d]);
    s += ") .. (";
    for (int d = 0; d < D; ++d) s += (d ? ", " : "") + std::to_string(gbox_.hi[d]);
    s += ") with " + std::to_string(ncomp_) + " component(s) (VALVEFLOW_BOUNDS_CHECKS)";
    throw Error(s);
  }
};

// Face-centred data of one patch: for each axis d, values on the faces normal to d, stored as
// CellData on the face index box (cells lo..hi+1 along d; face i sits at the low side of cell i).
template <int D>
class FaceData {
 public:
  FaceData() = default;
  FaceData(const Box<D>& box, int ncomp, int ghost) { define(box, ncomp, ghost); }
  void define(const Box<D>& box, int ncomp, int ghost) {
    box_ = box;
    for (int d = 0; d < D; ++d) faces_[d].define(box.grow_hi(d, 1), ncomp, ghost);
  }
  const Box<D>& box() const { return box_; }
  CellData<D>& operator[](int d) { return faces_[d]; }
  const CellData<D>& operator[](int d) const { return faces_[d]; }

 private:
  Box<D> box_;
  std::array<CellData<D>, D> faces_;
};

}  // namespace valveflow::amr
