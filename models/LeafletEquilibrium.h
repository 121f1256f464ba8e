// The loaded equilibrium of a valve leaflet's fiber net (docs/valves.md, "The leaflets' loaded
// fibers"): the closed leaflet under a uniform transmural pressure p, carried by two families of
// fibers, in the discrete form of Peskin & McQueen's equilibrium equations. On a net X_{j,k} (j across
// the leaflet from commissure to commissure, k from the attachment to the free edge) every node that
// is not held satisfies
//   p/4 (X_{j+1,k} − X_{j−1,k}) × (X_{j,k+1} − X_{j,k−1})
//     + Σ_{j' = j±1} T_c(|D|) D/|D| + Σ_{k' = k±1} T_r(|D|) D/|D| = 0,       D = X_{j',k'} − X_{j,k},
// the pressure's force on the node's quarter of its four neighbouring quads balanced by the link
// tensions. The tension of a family is T(ℓ) = T₀ ℓ²/(ℓ² + (c ℓ₀)²) (ℓ₀ the link's length in the
// first guess): about T₀ for a link of its first length and falling to 0 as a link shrinks, which
// keeps nodes from sliding along a fiber of constant tension (a constant-tension net is singular).
// Solved by Newton's method with the analytic Jacobian (Eigen's sparse LU), a backtracking line
// search on |F|, and continuation in p from a small fraction of it.
//
// The held nodes keep their first positions: the whole border of the net must be held (the
// attachment, the commissures, the free edge in its planes of symmetry), else the result says so.
#pragma once

#include <array>
#include <string>
#include <vector>

namespace valveflow::models {

struct LeafletNet {
  int J = 0, K = 0;                      // columns j = 0 … J, rows k = 0 … K
  std::vector<std::array<double, 3>> X;  // (J + 1)(K + 1) nodes, X[j (K + 1) + k]
  std::vector<char> held;                // per node: keeps its position
  int at(int j, int k) const { return j * (K + 1) + k; }
};

struct EquilibriumOptions {
  double pressure = 0;        // p: its force is +p/4 (X_{j+1} − X_{j−1}) × (X_{k+1} − X_{k−1})
  double Tc = 0, Tr = 0;      // T₀ of the circumferential (j) and the radial (k) links (force)
  double cc = 0.5, cr = 0.5;  // c of each family
  int steps = 8;              // continuation steps in p (p/steps, 2p/steps, …, p)
  int max_newton = 60;        // per step
  double tol = 1e-9;          // |F|∞ relative to p·(a quad's area)
};

struct EquilibriumResult {
  bool converged = false;
  int newton_iterations = 0;  // over all steps
  double residual = 0;        // |F|∞ at the end, force
  std::string why;            // when not converged
  LeafletNet net;
  // Per link the loaded length ℓ and tension T: circumferential (j, k)–(j + 1, k) at index j K' + k
  // (K' = K + 1), radial (j, k)–(j, k + 1) at j K + k.
  std::vector<double> circ_length, circ_tension, rad_length, rad_tension;
};

// The residual F (3 per node, 0 at held nodes) of the net under p.
std::vector<double> equilibrium_residual(const LeafletNet& net, const std::vector<double>& first_lengths_c,
                                         const std::vector<double>& first_lengths_r,
                                         const EquilibriumOptions& o, double p);

// ℓ₀ from `first`; Newton starts from `start` (the first net's positions when null).
EquilibriumResult solve_leaflet_equilibrium(const LeafletNet& first, const EquilibriumOptions& o,
                                            const std::vector<std::array<double, 3>>* start = nullptr);

}  // namespace valveflow::models
