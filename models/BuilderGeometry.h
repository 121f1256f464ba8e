// What the vessel and valve builders (models/AorticValve.cpp, models/MitralValve.cpp) share: the
// local frame of a vessel, springs at rest, the keys of a vessel's placement, the tube of target-held
// wall and the lofted leaflet membrane with its two fiber families.
#pragma once

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "models/StructureBuilders.h"

namespace valveflow::models::geometry {

using ib::Spring;
using ib::Structure;
using ib::Vec;

inline double distance(const Vec<3>& p, const Vec<3>& q) {
  return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                   (p[2] - q[2]) * (p[2] - q[2]));
}

// A linear spring (law 0, or a cable: law 2) at rest in the configuration X, of stiffness k (its
// length as rest and reference).
inline Spring at_rest(const std::vector<Vec<3>>& X, int a, int b, double k, int family, int law = 0) {
  Spring s{a, b, k, distance(X[a], X[b]), law};
  s.family = family;
  s.ref = s.rest;
  return s;
}

// The local frame of a vessel along axis a: X = centre + u e₁ + v e₂ + z e_a, e₁, e₂ the axes after a.
struct Frame {
  int a = 2;
  Vec<3> c{};
  Vec<3> at(double u, double v, double z) const {
    Vec<3> X = c;
    X[(a + 1) % 3] += u;
    X[(a + 2) % 3] += v;
    X[a] += z;
    return X;
  }
  Vec<3> polar(double r, double theta, double z) const {
    return at(r * std::cos(theta), r * std::sin(theta), z);
  }
};
// From structure.axis and structure.center.
Frame frame(const StructureInput& in);
// structure.spacing, or half a finest cell.
double spacing(const StructureInput& in);

// The keys of a vessel's placement: radius, axis, rotation, spacing (docs name every builder that reads
// them).
std::vector<BuilderKey> placement_keys();
// structure.gap, the distance between neighbouring leaflets' free edges as built.
BuilderKey gap_key();

// InputError unless the cylinder of radius R about the axis lies inside the domain's sides with two
// finest cells to spare.
void check_fits(const StructureInput& in, const Frame& f, double R, const char* what);

// A tube from the domain's face to the face along the frame's axis, of wall radius r(θ, z) (z from
// the frame's centre along the axis): `layers` surfaces r + l·width/(layers − 1) (fewer when they
// would lie closer than a finest cell h: 1 + ⌊width/h⌋ at most), rings at equal arc
// length along the meridian at angle θ_m, nodes at equal arc length around each ring (at least 12),
// springs along the rings, the axis and across the layers at rest in their shape (stiffness K_s/ℓ),
// the end rings anchored; family 0 = `family`. R_max bounds r + width (for the node count).
Structure<3> tube(const StructureInput& in, const Frame& f, const std::function<double(double, double)>& r,
                  double theta_m, double z_lo, double z_hi, double R_max, const std::string& family);

// A leaflet lofted from its attachment curve A(x) to its free edge F(x), x ∈ [0, 1]: columns
// j = 0 … J from A(j/J) to F(j/J), rows k = 0 … K, X = (1 − v) A + v F (v = k/K) minus
// belly·4v(1 − v) sin(πx) along the axis. The attachment row is anchored; the end columns are single
// nodes (`single_ends`: all the rows' fibers meet at a commissure, A(0) = F(0)) or whole anchored
// columns (a commissural post along the wall). Commissural fibers along the rows (family fc),
// radial fibers along the columns (family fr): linear springs at rest, stiffness S Δ/ℓ with Δ the
// width of membrane a link carries, measured perpendicular to it (a uniform strain ε stores
// ½ ε² S × area).
struct Loft {
  int first = 0, J = 0, K = 0;
  bool single_ends = true;
  int node(int j, int k) const {
    if (single_ends) {
      if (j == 0) return first;
      if (j == J) return first + 1;
      return first + 2 + (j - 1) * (K + 1) + k;
    }
    return first + j * (K + 1) + k;
  }
  bool anchored(int j, int k) const { return k == 0 || j == 0 || j == J; }
  // Names the loft's node sets: all its nodes `whole`, and its nodes among "free_edge" (row K) and
  // "attachment" (the anchored ones) of the structure.
  void add_sets(Structure<3>& s, const std::string& whole) const;
};
Loft loft(Structure<3>& s, const Frame& f, const std::function<Vec<3>(double)>& A,
          const std::function<Vec<3>(double)>& F, int J, int K, double Sc, double Sr, int fc, int fr,
          bool single_ends, double belly);

// The columns J (even when `even`) and rows K of a loft from A to F with no link longer than ds: J
// from the fastest |∂X/∂x| over the rows, K from the longest column.
std::pair<int, int> loft_counts(const std::function<Vec<3>(double)>& A,
                                const std::function<Vec<3>(double)>& F, double ds, bool even);

// The arc length of a curve over [0, 1] (256 chords).
double arc_length(const std::function<Vec<3>(double)>& curve);

}  // namespace valveflow::models::geometry
