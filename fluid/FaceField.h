// FaceField<D>: face-centred data on one level — for each axis d, a LevelData on the face layout
// (each box grown by one face along d; face i sits at the low side of cell i), with ghost faces
// filled from neighbouring boxes and periodic images like cell data. Boxes that share a face both
// hold it; the values agree because both compute it from the same cells.
#pragma once

#include <array>
#include <vector>

#include "amr/CellData.h"
#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::fluid {

template <int D>
class FaceField {
 public:
  FaceField() = default;
  FaceField(const amr::Level<D>& level, int ncomp, int ghost) { define(level, ncomp, ghost); }
  void define(const amr::Level<D>& level, int ncomp, int ghost);

  amr::LevelData<D>& operator[](int d) { return faces_[d]; }
  const amr::LevelData<D>& operator[](int d) const { return faces_[d]; }
  int num_local() const { return faces_[0].num_local(); }
  // Face ghosts from neighbouring boxes and periodic images (geometry of the cell level).
  void fill_boundary(const amr::Geometry<D>& geom);
  // The faces of local patch li as one FaceData (a copy, for kernels that take FaceData).
  amr::FaceData<D> patch(int li) const;
  void fill(double v);

 private:
  std::array<amr::Layout<D>, D> layouts_;
  std::array<amr::LevelData<D>, D> faces_;
};

// Face averages ½(q_{i−e_d} + q_i) of component c + d of cell data q (ghosts filled) into faces[d].
template <int D>
void average_to_faces(const amr::LevelData<D>& q, int c, FaceField<D>& faces);

// Σ_d (u_{i+e_d} − u_i)/h_d: the divergence of face-normal velocities, into component dc of div.
template <int D>
void face_divergence(const FaceField<D>& u, amr::LevelData<D>& div, int dc, const amr::Level<D>& level);

// u_d −= s·(φ_i − φ_{i−e_d})/h_d on every face of every patch, ghost faces included where φ has ghosts.
template <int D>
void subtract_face_gradient(FaceField<D>& u, double s, const amr::LevelData<D>& phi,
                            const amr::Level<D>& level);

// u_d = s·(φ_i − φ_{i−e_d})/h_d on the same faces, the others zero: what zeroing u and then
// subtract_face_gradient(u, −s, …) give, to the bit, without reading u.
template <int D>
void set_face_gradient(FaceField<D>& u, double s, const amr::LevelData<D>& phi, const amr::Level<D>& level);

}  // namespace valveflow::fluid
