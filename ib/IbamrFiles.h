// Structures from IBAMR's input files (IBStandardInitializer's formats), BASE.vertex and, when present,
// BASE.spring, BASE.beam, BASE.target, BASE.anchor:
//   .vertex  N, then N lines "x y [z]" (D numbers);
//   .spring  M, then M lines "a b k L₀ [law [parameters…]]": nodes a, b (0-based), stiffness k > 0,
//            rest length L₀ ≥ 0, the law index (ib::spring_law: 0 linear, IBAMR's default; 1
//            exponential with its parameter a; others as registered) and exactly the law's parameters;
//   .beam    M, then M lines "prev mid next k [C_x C_y (C_z)]": bending stiffness k > 0 and the
//            reference curvature C (default 0, a straight beam); a node is the middle of one beam at most;
//   .target  M, then M lines "node k [damping]": a target point at the node's position in the file,
//            stiffness k > 0, damping η ≥ 0 (default 0);
//   .anchor  M, then M lines "node": the node stays where it is and neither spreads nor interpolates.
// Everything after `!`, `#` or `%` on a line is a comment (a comment `family=NAME` on a spring or beam
// line puts it in fiber family NAME: write_ibamr_structure keeps the families so); blank lines are
// skipped. Each error is an
// InputError naming the file and the line: a missing or wrong count, a non-number, a missing field, an
// index out of range, a spring joining a node to itself or listed twice, a non-positive stiffness, a
// node named twice as a target or anchor, more or fewer lines than the count.
#pragma once

#include <filesystem>
#include <string>

#include "amr/Geometry.h"
#include "ib/Structure.h"

namespace valveflow::ib {

template <int D>
Structure<D> read_ibamr_structure(const std::filesystem::path& base, const std::string& name);

// BASE.vertex and, for what the structure has, BASE.spring, .beam, .target, .anchor, with each
// spring's and beam's family in a `# family=NAME` comment. Springs joining the same nodes are merged
// (same law, rest length and parameters: their stiffnesses add), in the first one's family. InputError when the structure does
// not fit the format: two such springs that differ, a node in the middle of two beams, a target not
// at its node (IBAMR's targets are at the vertices). Node sets and kinematic motions are not written.
template <int D>
void write_ibamr_structure(const std::filesystem::path& base, const Structure<D>& s);

// InputError naming the structure and node when a node lies outside a non-periodic side of g.
template <int D>
void check_inside(const Structure<D>& s, const amr::Geometry<D>& g);

}  // namespace valveflow::ib
