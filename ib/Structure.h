// A Lagrangian structure (paper §2.2): nodes X_q and the forces between them, as nodal forces (the
// force density times the node's Lagrangian volume Δq Δr Δs, what spreading (2.12) takes), each
// F_q = −∂E/∂X_q of the elastic energy E below:
//   springs  between nodes a and b, tension T(|d|) along d = X_b − X_a by a law chosen by index
//            (IBAMR's spring function index): law 0 linear, T = k(|d| − L₀) (L₀ = 0: a
//            zero-rest-length spring, T = k|d|); law 1 exponential (collagen-like),
//            T = k L₀ (e^{a ε} − 1)/a with the strain ε = (|d| − L₀)/L₀ and p[0] = a > 0; law 2
//            a cable, T = k max(|d| − L₀, 0) (slack in compression); other laws registered with
//            register_spring_law. E = ∫_{L₀}^{|d|} T.
//   beams    bending about a reference configuration (the paper's (3.71), IBAMR's beams): nodes
//            prev, mid, next, E = ½ k |X_next − 2 X_mid + X_prev − C|², C the reference curvature
//            (that difference in the configuration that carries no bending force).
//   targets  a node tied to a position X₀(t) by F = k (X₀(t) − X) − η U, U the node's velocity
//            (η = 0: E = ½ k |X₀ − X|²). X₀(t) = target_motion(X₀, t) when the structure has a
//            target motion, else X₀.
//   anchors  nodes that stay where they are and neither spread nor interpolate (boundary anchor
//            points: the forces on them go into the wall they are attached to). An anchor may be
//            kinematic instead (move_anchors): exactly at motion(X₀, t), its force going into what
//            moves it (a papillary muscle), still neither spreading nor interpolating.
// Named node sets (Structure::sets: "attachment", "free_edge", "papillary", …) name parts of a
// structure so that scene keys and records can address them: the targets a motion moves
// (move_set), the load a leaflet puts on the fluid (net_force).
// Springs and beams belong to named families (Structure::families), so that records can be kept per
// family. Positions are not wrapped into a periodic domain (a structure across a periodic side keeps
// its shape); the transfer operators wrap.
#pragma once

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "amr/Error.h"

namespace valveflow::ib {

template <int D>
using Vec = std::array<double, D>;

// A tension law of a spring: T(ℓ) and E(ℓ) = ∫_{L₀}^{ℓ} T for stiffness k, rest length L₀ and up to
// kMaxLawParams parameters.
constexpr int kMaxLawParams = 4;
struct SpringLaw {
  std::string name;
  int params = 0;  // how many parameters the law reads
  double (*tension)(double len, double k, double rest, const double* p) = nullptr;
  double (*energy)(double len, double k, double rest, const double* p) = nullptr;
  // "" when the parameters are acceptable for stiffness k and rest length L₀, else why not.
  std::string (*check)(double k, double rest, const double* p) = nullptr;
};
// The law of an index (0 linear, 1 exponential, 2 cable, others as registered); InputError for an unknown
// one.
const SpringLaw& spring_law(int index);
bool has_spring_law(int index);
// "0 (linear), 1 (exponential), …": the registered laws, for messages.
std::string known_spring_laws();
// Registers a law under a new index (InputError when the index is taken).
void register_spring_law(int index, SpringLaw law);

struct Spring {
  int a = 0, b = 0;
  double k = 0;     // stiffness (force per length)
  double rest = 0;  // rest length L₀
  int law = 0;      // spring_law(law)
  std::array<double, kMaxLawParams> p{};
  int family = 0;  // index into Structure::families
  double ref = 0;  // reference length for the stretch |d|/ref (0: set from the first configuration)
};

template <int D>
struct Beam {
  int prev = 0, mid = 0, next = 0;
  double k = 0;  // bending stiffness
  Vec<D> C{};    // reference curvature: X_next − 2 X_mid + X_prev where the beam is unbent
  int family = 0;
};

template <int D>
struct Target {
  int node = 0;
  double k = 0;        // stiffness (force per length)
  double damping = 0;  // η (force per velocity)
  Vec<D> X0{};
};

// The law of the last index asked for: the registry (locked) is searched only when the index changes,
// not once per spring.
struct LawCache {
  int index = -1;
  const SpringLaw* law = nullptr;
  const SpringLaw& operator()(int i) {
    if (i != index) law = &spring_law(i), index = i;
    return *law;
  }
};

template <int D>
struct Structure {
  std::string name;
  std::vector<Vec<D>> X;
  std::vector<Spring> springs;
  std::vector<Beam<D>> beams;
  std::vector<Target<D>> targets;
  std::vector<int> anchors;
  std::vector<std::string> families{"fibers"};
  // Named node sets: each a list of node indices (in increasing order, each once).
  std::map<std::string, std::vector<int>> sets;
  using Motion = std::function<Vec<D>(const Vec<D>& X0, double t)>;
  // X₀(t) of a moving target from its X₀ (empty: targets stay at X₀), for the targets that no
  // motion of a set (move_set) moves.
  Motion target_motion;

  int size() const { return static_cast<int>(X.size()); }

  Vec<D> target_position(const Target<D>& g, double t) const {
    if (!motion_of_node_.empty())
      if (const int m = motion_of_node_[static_cast<std::size_t>(g.node)]; m >= 0)
        return set_motions_[static_cast<std::size_t>(m)](g.X0, t);
    return target_motion ? target_motion(g.X0, t) : g.X0;
  }

  // The nodes of set `set_name`; InputError naming the structure and the sets it has when it has none
  // of that name.
  const std::vector<int>& set(const std::string& set_name) const {
    const auto it = sets.find(set_name);
    if (it == sets.end()) {
      std::string known;
      for (const auto& [n, v] : sets) known += (known.empty() ? "" : ", ") + n;
      throw InputError("structure '" + name + "' has no node set '" + set_name + "' (" +
                       (known.empty() ? std::string("it has none") : "it has " + known) + ")");
    }
    return it->second;
  }
  // Adds nodes to set `set_name` (made when new), keeping it sorted and each node once.
  void add_to_set(const std::string& set_name, const std::vector<int>& nodes) {
    auto& v = sets[set_name];
    v.insert(v.end(), nodes.begin(), nodes.end());
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  }
  // The targets on the nodes of set `set_name` move by `motion` (X₀(t) = motion(X₀, t)), the others as
  // before; InputError when the set does not exist or holds no target.
  void move_set(const std::string& set_name, Motion motion) {
    const std::vector<int>& nodes = set(set_name);
    if (motion_of_node_.empty()) motion_of_node_.assign(X.size(), -1);
    std::vector<char> in(X.size(), 0);
    for (int q : nodes) in[static_cast<std::size_t>(q)] = 1;
    bool any = false;
    for (const Target<D>& g : targets) any = any || in[static_cast<std::size_t>(g.node)];
    if (!any)
      throw InputError("structure '" + name + "': node set '" + set_name + "' holds no target to move");
    for (int q : nodes) motion_of_node_[static_cast<std::size_t>(q)] = static_cast<int>(set_motions_.size());
    set_motions_.push_back(std::move(motion));
  }

  // The anchors among the nodes of set `set_name` become kinematic: at time t each is exactly at
  // motion(X₀, t), X₀ its present position. InputError when the set does not exist or holds no anchor.
  void move_anchors(const std::string& set_name, Motion motion) {
    const std::vector<int>& nodes = set(set_name);
    std::vector<char> anchored(X.size(), 0);
    for (int a : anchors) anchored[static_cast<std::size_t>(a)] = 1;
    bool any = false;
    for (int q : nodes)
      if (anchored[static_cast<std::size_t>(q)]) {
        kinematic_.push_back({q, X[static_cast<std::size_t>(q)]});
        any = true;
      }
    if (!any)
      throw InputError("structure '" + name + "': node set '" + set_name + "' holds no anchor to move");
    kinematic_motions_.push_back(std::move(motion));
    kinematic_motion_of_.resize(kinematic_.size(), static_cast<int>(kinematic_motions_.size()) - 1);
  }
  // The kinematic anchors at time t: node index and position.
  std::vector<std::pair<int, Vec<D>>> kinematic_positions(double t) const {
    std::vector<std::pair<int, Vec<D>>> v;
    for (std::size_t i = 0; i < kinematic_.size(); ++i)
      v.push_back({kinematic_[i].first, kinematic_motions_[static_cast<std::size_t>(kinematic_motion_of_[i])](
                                            kinematic_[i].second, t)});
    return v;
  }

  // The net force Σ F_q the nodes `nodes` (all when null) put on the fluid, F = forces(Y, t) the nodal
  // forces of Y (computed once for any number of sets; anchors left out: their force goes into the
  // wall), and its torque Σ (Y_q − c) × F_q about c (2D: the z component in torque[0]).
  void net_force(const std::vector<Vec<D>>& Y, const std::vector<Vec<D>>& F, const std::vector<int>* nodes,
                 const Vec<D>& c, Vec<D>& force, Vec<3>& torque) const {
    std::vector<char> anchored(Y.size(), 0);
    for (int a : anchors) anchored[static_cast<std::size_t>(a)] = 1;
    force = Vec<D>{};
    torque = Vec<3>{};
    const auto add = [&](int q) {
      if (anchored[static_cast<std::size_t>(q)]) return;
      const Vec<D>& f = F[static_cast<std::size_t>(q)];
      Vec<3> r{}, g{};
      for (int d = 0; d < D; ++d) {
        force[d] += f[d];
        r[d] = Y[static_cast<std::size_t>(q)][d] - c[d];
        g[d] = f[d];
      }
      if constexpr (D == 2) {
        torque[0] += r[0] * g[1] - r[1] * g[0];
      } else {
        torque[0] += r[1] * g[2] - r[2] * g[1];
        torque[1] += r[2] * g[0] - r[0] * g[2];
        torque[2] += r[0] * g[1] - r[1] * g[0];
      }
    };
    if (nodes)
      for (int q : *nodes) add(q);
    else
      for (int q = 0; q < size(); ++q) add(q);
  }

  // The nodal forces of the configuration Y (Y.size() == X.size()) at time t; U the nodes' velocities
  // for the targets' damping (nullptr: no damping force).
  std::vector<Vec<D>> forces(const std::vector<Vec<D>>& Y, double t = 0,
                             const std::vector<Vec<D>>* U = nullptr) const {
    std::vector<Vec<D>> F(Y.size(), Vec<D>{});
    LawCache laws;
    for (const Spring& s : springs) {
      Vec<D> d{};
      double len2 = 0;
      for (int c = 0; c < D; ++c) {
        d[c] = Y[s.b][c] - Y[s.a][c];
        len2 += d[c] * d[c];
      }
      // T d/|d|; the linear law is k d − k L₀ d/|d|.
      const double len = std::sqrt(len2);
      double f = 0;
      if (s.law == 0)
        f = s.rest == 0 ? s.k : (len > 0 ? s.k * (len - s.rest) / len : 0.0);
      else
        f = len > 0 ? laws(s.law).tension(len, s.k, s.rest, s.p.data()) / len : 0.0;
      for (int c = 0; c < D; ++c) {
        F[s.a][c] += f * d[c];
        F[s.b][c] -= f * d[c];
      }
    }
    for (const Beam<D>& b : beams) {
      // r = X_next − 2 X_mid + X_prev − C;  −∂E/∂X: −k r, 2k r, −k r.
      for (int c = 0; c < D; ++c) {
        const double r = b.k * (Y[b.next][c] - 2 * Y[b.mid][c] + Y[b.prev][c] - b.C[c]);
        F[b.prev][c] -= r;
        F[b.mid][c] += 2 * r;
        F[b.next][c] -= r;
      }
    }
    for (const Target<D>& g : targets) {
      const Vec<D> X0 = target_position(g, t);
      for (int c = 0; c < D; ++c) {
        F[g.node][c] += g.k * (X0[c] - Y[g.node][c]);
        if (U && g.damping != 0) F[g.node][c] -= g.damping * (*U)[g.node][c];
      }
    }
    return F;
  }

  // The elastic energy of Y at time t: Σ E(|d|) over the springs, ½k|D²X − C|² over the beams and
  // ½k|X₀(t) − X|² over the targets.
  double energy(const std::vector<Vec<D>>& Y, double t = 0) const {
    double e = 0;
    LawCache laws;
    for (const Spring& s : springs) {
      const double len = length(Y, s);
      if (s.law == 0)
        e += 0.5 * s.k * (len - s.rest) * (len - s.rest);
      else
        e += laws(s.law).energy(len, s.k, s.rest, s.p.data());
    }
    for (const Beam<D>& b : beams)
      for (int c = 0; c < D; ++c) {
        const double r = Y[b.next][c] - 2 * Y[b.mid][c] + Y[b.prev][c] - b.C[c];
        e += 0.5 * b.k * r * r;
      }
    for (const Target<D>& g : targets) {
      const Vec<D> X0 = target_position(g, t);
      double r2 = 0;
      for (int c = 0; c < D; ++c) r2 += (X0[c] - Y[g.node][c]) * (X0[c] - Y[g.node][c]);
      e += 0.5 * g.k * r2;
    }
    return e;
  }

  static double length(const std::vector<Vec<D>>& Y, const Spring& s) {
    double len2 = 0;
    for (int c = 0; c < D; ++c) len2 += (Y[s.b][c] - Y[s.a][c]) * (Y[s.b][c] - Y[s.a][c]);
    return std::sqrt(len2);
  }

  // Springs with no reference length get their length in the current configuration.
  void set_reference_lengths() {
    for (Spring& s : springs)
      if (s.ref == 0) s.ref = s.rest > 0 ? s.rest : length(X, s);
  }

  // Per family, the least and the largest stretch |d|/ref of its springs in Y (±inf... none: NaN).
  std::vector<std::pair<double, double>> stretch_range(const std::vector<Vec<D>>& Y) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    std::vector<std::pair<double, double>> r(families.size(), {nan, nan});
    for (const Spring& s : springs) {
      if (!(s.ref > 0)) continue;
      const double lam = length(Y, s) / s.ref;
      auto& [lo, hi] = r[static_cast<std::size_t>(s.family)];
      lo = std::isnan(lo) ? lam : std::min(lo, lam);
      hi = std::isnan(hi) ? lam : std::max(hi, lam);
    }
    return r;
  }

  // Error naming the structure when a spring, beam or target names a node it does not have, a family
  // it does not have, or an unknown law or bad parameters, and when a node is both a target and an
  // anchor (an anchor stays put; a target is pulled towards its point: one or the other).
  void check() const {
    const auto bad = [&](const std::string& what, int i) {
      throw InputError("structure '" + name + "': " + what + " names node " + std::to_string(i) + " of " +
                       std::to_string(size()));
    };
    const auto node = [&](const std::string& what, int i) {
      if (i < 0 || i >= size()) bad(what, i);
    };
    const auto family = [&](const std::string& what, int f) {
      if (f < 0 || f >= static_cast<int>(families.size()))
        throw InputError("structure '" + name + "': " + what + " is of family " + std::to_string(f) +
                         "; the structure has " + std::to_string(families.size()));
    };
    // Numbers that are not numbers, or negative stiffnesses (a spring that pushes its nodes apart
    // the more they stretch), are refused here, before a step is taken.
    const auto number = [&](const std::string& what, const std::string& field, double v, bool signed_ok) {
      if (!std::isfinite(v) || (!signed_ok && v < 0))
        throw InputError("structure '" + name + "': " + what + " has " + field + " = " +
                         (std::ostringstream() << v).str() +
                         (std::isfinite(v) ? ", which must not be negative" : ", not a number"));
    };
    for (std::size_t q = 0; q < X.size(); ++q)
      for (int c = 0; c < D; ++c)
        number("node " + std::to_string(q), std::string(1, "xyz"[c]), X[q][c], true);
    for (std::size_t s = 0; s < springs.size(); ++s) {
      const std::string what = "spring " + std::to_string(s);
      number(what, "k", springs[s].k, false);
      number(what, "rest", springs[s].rest, false);
      for (double v : springs[s].p) number(what, "a law parameter", v, true);
      node(what, springs[s].a);
      node(what, springs[s].b);
      family(what, springs[s].family);
      const SpringLaw& law = spring_law(springs[s].law);
      if (law.check)
        if (const std::string why = law.check(springs[s].k, springs[s].rest, springs[s].p.data());
            !why.empty())
          throw InputError("structure '" + name + "': " + what + " (law " + law.name + "): " + why);
    }
    for (std::size_t b = 0; b < beams.size(); ++b) {
      const std::string what = "beam " + std::to_string(b);
      number(what, "k", beams[b].k, false);
      for (int c = 0; c < D; ++c) number(what, "a curvature", beams[b].C[c], true);
      node(what, beams[b].prev);
      node(what, beams[b].mid);
      node(what, beams[b].next);
      family(what, beams[b].family);
    }
    for (std::size_t t = 0; t < targets.size(); ++t) {
      const std::string what = "target " + std::to_string(t);
      node(what, targets[t].node);
      number(what, "k", targets[t].k, false);
      number(what, "damping", targets[t].damping, false);
      for (int c = 0; c < D; ++c) number(what, "a position", targets[t].X0[c], true);
    }
    for (std::size_t a = 0; a < anchors.size(); ++a) node("anchor " + std::to_string(a), anchors[a]);
    for (const auto& [set_name, nodes] : sets) {
      if (!valid_set_name(set_name))
        throw InputError("structure '" + name + "': '" + set_name +
                         "' is not a node set name (a letter or '_', then letters, digits, '_' or '-')");
      for (int q : nodes) node("node set '" + set_name + "'", q);
    }
    std::vector<char> anchored(static_cast<std::size_t>(size()), 0);
    for (int a : anchors) anchored[static_cast<std::size_t>(a)] = 1;
    for (std::size_t t = 0; t < targets.size(); ++t)
      if (anchored[static_cast<std::size_t>(targets[t].node)])
        throw InputError("structure '" + name + "': node " + std::to_string(targets[t].node) +
                         " is both target " + std::to_string(t) + " and an anchor; make it one or the other");
  }

  static bool valid_set_name(const std::string& n) {
    if (n.empty() || !(std::isalpha(static_cast<unsigned char>(n[0])) || n[0] == '_')) return false;
    for (char ch : n)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-')) return false;
    return true;
  }

  // The family index of a name, added when new.
  int family(const std::string& f) {
    for (std::size_t i = 0; i < families.size(); ++i)
      if (families[i] == f) return static_cast<int>(i);
    families.push_back(f);
    return static_cast<int>(families.size()) - 1;
  }

 private:
  std::vector<Motion> set_motions_;
  std::vector<std::pair<int, Vec<D>>> kinematic_;  // kinematic anchors: node, X₀
  std::vector<Motion> kinematic_motions_;
  std::vector<int> kinematic_motion_of_;  // per kinematic anchor, its motion
  std::vector<int> motion_of_node_;       // per node, the index of its set's motion, −1 none
};

// A closed ellipse of n nodes (2D), equally spaced in the angle, with zero-rest-length springs between
// neighbours of stiffness T/Δs₀, Δs₀ = 2π√(ab)/n: a membrane of tension T·(stretch) whose relaxed
// circle of radius √(ab) (the same area) holds the pressure jump T/√(ab) (Laplace).
inline Structure<2> ellipse(const std::string& name, Vec<2> centre, double a, double b, int n, double T) {
  Structure<2> s;
  s.name = name;
  const double ds0 = 2 * M_PI * std::sqrt(a * b) / n;
  for (int q = 0; q < n; ++q) {
    const double th = 2 * M_PI * q / n;
    s.X.push_back({centre[0] + a * std::cos(th), centre[1] + b * std::sin(th)});
    s.springs.push_back({q, (q + 1) % n, T / ds0, 0.0});
  }
  return s;
}

// The area enclosed by a closed polygon of the nodes in order (2D, the shoelace formula).
inline double enclosed_area(const std::vector<Vec<2>>& X) {
  double a = 0;
  for (std::size_t q = 0; q < X.size(); ++q) {
    const auto& p = X[q];
    const auto& r = X[(q + 1) % X.size()];
    a += p[0] * r[1] - r[0] * p[1];
  }
  return 0.5 * a;
}

}  // namespace valveflow::ib

namespace valveflow::ib {

// A closed ellipsoidal membrane of n nodes (3D): the Fibonacci points of the unit sphere scaled by
// the semi-axes, each joined to its k nearest neighbours on the sphere by zero-rest-length springs of
// stiffness T/h_s (h_s the mean spacing √(4π/n) on the sphere of the same mean radius). Like the
// ellipse, it pulls itself towards the sphere of its volume.
inline Structure<3> ellipsoid(const std::string& name, Vec<3> centre, Vec<3> semi, int n, double T,
                              int k = 6) {
  Structure<3> s;
  s.name = name;
  std::vector<Vec<3>> unit(n);
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int q = 0; q < n; ++q) {
    const double z = 1 - 2 * (q + 0.5) / n, r = std::sqrt(1 - z * z), th = golden * q;
    unit[q] = {r * std::cos(th), r * std::sin(th), z};
    s.X.push_back({centre[0] + semi[0] * unit[q][0], centre[1] + semi[1] * unit[q][1],
                   centre[2] + semi[2] * unit[q][2]});
  }
  const double R = std::cbrt(semi[0] * semi[1] * semi[2]);
  const double hs = R * std::sqrt(4 * M_PI / n);
  // The k nearest of each point: candidates from the cells of a grid over [−1, 1]³ around it, the
  // grid's cell ~2 spacings wide, the search widened until k are found within the searched radius.
  const double cell = 2 * std::sqrt(4 * M_PI / n);
  const int m = std::max(1, static_cast<int>(std::ceil(2 / cell)));
  const auto bin = [&](double x) { return std::clamp(static_cast<int>((x + 1) / 2 * m), 0, m - 1); };
  std::vector<std::vector<int>> grid(static_cast<std::size_t>(m) * m * m);
  const auto at = [&](int i, int j, int l) -> std::vector<int>& {
    return grid[(static_cast<std::size_t>(i) * m + j) * m + l];
  };
  for (int q = 0; q < n; ++q) at(bin(unit[q][0]), bin(unit[q][1]), bin(unit[q][2])).push_back(q);
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::pair<double, int>> d;
  for (int q = 0; q < n; ++q) {
    const int bi = bin(unit[q][0]), bj = bin(unit[q][1]), bl = bin(unit[q][2]);
    for (int r = 1;; ++r) {
      d.clear();
      for (int i = std::max(0, bi - r); i <= std::min(m - 1, bi + r); ++i)
        for (int j = std::max(0, bj - r); j <= std::min(m - 1, bj + r); ++j)
          for (int l = std::max(0, bl - r); l <= std::min(m - 1, bl + r); ++l)
            for (int p : at(i, j, l)) {
              if (p == q) continue;
              double r2 = 0;
              for (int c = 0; c < 3; ++c) r2 += (unit[p][c] - unit[q][c]) * (unit[p][c] - unit[q][c]);
              d.push_back({r2, p});
            }
      // Found when k candidates lie within r cells: nothing outside the searched block is nearer.
      if (static_cast<int>(d.size()) >= k) {
        std::partial_sort(d.begin(), d.begin() + k, d.end());
        const double reach = (r * 2.0 / m);
        if (d[k - 1].first <= reach * reach || r >= m) break;
      } else if (r >= m) {
        break;
      }
    }
    const int found = std::min<int>(k, static_cast<int>(d.size()));
    for (int j = 0; j < found; ++j) pairs.push_back(std::minmax(q, d[j].second));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& [a, b] : pairs) s.springs.push_back({a, b, T / hs, 0.0});
  return s;
}

}  // namespace valveflow::ib

namespace valveflow::ib {

// A thick elliptical shell (2D, the thick shell of Griffith & Peskin's order-of-accuracy study):
// `layers` rings at ρ_j = −w/2 + (j + ½) w/layers off the ellipse of semi-axes a, b (the node of angle
// θ at ((a + ρ) cos θ, (b + ρ) sin θ)), n nodes each at the same angles, zero-rest-length springs
// between neighbours on a ring. The tension density across the shell is σ(ρ) = σ₀ (1 + cos(2πρ/w))/2,
// smooth and vanishing at both faces, with σ₀ = 2T/w so that the whole shell carries the tension T
// of the thin membrane (ellipse above): a ring's springs have stiffness σ(ρ_j) (w/layers) / Δs₀.
inline Structure<2> thick_ellipse(const std::string& name, Vec<2> centre, double a, double b, double w,
                                  int layers, int n, double T) {
  Structure<2> s;
  s.name = name;
  const double ds0 = 2 * M_PI * std::sqrt(a * b) / n, dr = w / layers, sigma0 = 2 * T / w;
  for (int j = 0; j < layers; ++j) {
    const double rho = -0.5 * w + (j + 0.5) * dr;
    const double sigma = 0.5 * sigma0 * (1 + std::cos(2 * M_PI * rho / w));
    for (int q = 0; q < n; ++q) {
      const double th = 2 * M_PI * q / n;
      s.X.push_back({centre[0] + (a + rho) * std::cos(th), centre[1] + (b + rho) * std::sin(th)});
      s.springs.push_back({j * n + q, j * n + (q + 1) % n, sigma * dr / ds0, 0.0});
    }
  }
  return s;
}

// A straight fiber (2D or 3D) of n ≥ 3 nodes from A to B: linear springs between neighbours with
// their spacing Δs as rest length and stiffness K_s/Δs (K_s the stretching stiffness, a force), and
// straight beams about each inner node of stiffness K_b/Δs³ (K_b the bending stiffness, force ×
// length²): the discrete energy of ½K_s∫(|X′| − 1)² ds + ½K_b∫|X″|² ds. `anchor_start`, `anchor_end`
// anchor the end nodes (to attach the fiber to a wall at the domain boundary). Node sets "start" and
// "end" (as for curved_fiber).
template <int D>
Structure<D> fiber(const std::string& name, Vec<D> A, Vec<D> B, int n, double Ks, double Kb,
                   bool anchor_start, bool anchor_end) {
  Structure<D> s;
  s.name = name;
  double L = 0;
  for (int d = 0; d < D; ++d) L += (B[d] - A[d]) * (B[d] - A[d]);
  const double ds = std::sqrt(L) / (n - 1);
  for (int q = 0; q < n; ++q) {
    Vec<D> x{};
    for (int d = 0; d < D; ++d) x[d] = A[d] + (B[d] - A[d]) * q / (n - 1);
    s.X.push_back(x);
  }
  for (int q = 0; q + 1 < n; ++q) s.springs.push_back({q, q + 1, Ks / ds, ds});
  if (Kb > 0)
    for (int q = 1; q + 1 < n; ++q) s.beams.push_back({q - 1, q, q + 1, Kb / (ds * ds * ds), Vec<D>{}});
  if (anchor_start) s.anchors.push_back(0);
  if (anchor_end) s.anchors.push_back(n - 1);
  s.sets["start"] = {0};
  s.sets["end"] = {n - 1};
  return s;
}

// A fiber through the given points (2D or 3D, at least 3), at rest in that shape: linear springs
// between neighbours with their distance ℓ as rest length and stiffness K_s/ℓ, and beams about each
// inner node of stiffness K_b/ℓ̄³ (ℓ̄ the mean of its two segments) whose reference curvature is the
// points' own, X_next − 2X_mid + X_prev (3.71): a curved wall that resists stretching and bending
// away from its shape. `anchor_start`, `anchor_end` anchor the end nodes.
template <int D>
Structure<D> curved_fiber(const std::string& name, const std::vector<Vec<D>>& X, double Ks, double Kb,
                          bool anchor_start, bool anchor_end) {
  Structure<D> s;
  s.name = name;
  s.X = X;
  const int n = static_cast<int>(X.size());
  const auto dist = [&](int a, int b) {
    double L = 0;
    for (int d = 0; d < D; ++d) L += (X[b][d] - X[a][d]) * (X[b][d] - X[a][d]);
    return std::sqrt(L);
  };
  for (int q = 0; q + 1 < n; ++q) s.springs.push_back({q, q + 1, Ks / dist(q, q + 1), dist(q, q + 1)});
  if (Kb > 0)
    for (int q = 1; q + 1 < n; ++q) {
      const double l = 0.5 * (dist(q - 1, q) + dist(q, q + 1));
      Vec<D> C{};
      for (int d = 0; d < D; ++d) C[d] = X[q + 1][d] - 2 * X[q][d] + X[q - 1][d];
      s.beams.push_back({q - 1, q, q + 1, Kb / (l * l * l), C});
    }
  if (anchor_start) s.anchors.push_back(0);
  if (anchor_end) s.anchors.push_back(n - 1);
  s.sets["start"] = {0};
  s.sets["end"] = {n - 1};
  return s;
}

// n points at equal arc length along the graph y = f(x), x from x0 to x1 (2D), found on a polyline of
// 64 n segments: a channel wall.
template <class F>
std::vector<Vec<2>> graph_points(const F& f, double x0, double x1, int n) {
  const int m = 64 * n;
  std::vector<double> xs(m + 1), arc(m + 1, 0.0);
  for (int i = 0; i <= m; ++i) xs[i] = x0 + (x1 - x0) * i / m;
  double y_prev = f(xs[0]);
  for (int i = 1; i <= m; ++i) {
    const double y = f(xs[i]);
    arc[i] = arc[i - 1] + std::hypot(xs[i] - xs[i - 1], y - y_prev);
    y_prev = y;
  }
  std::vector<Vec<2>> X;
  int i = 0;
  for (int q = 0; q < n; ++q) {
    const double target = arc[m] * q / (n - 1);
    while (i + 1 < m && arc[i + 1] < target) ++i;
    const double a =
        arc[i + 1] > arc[i] ? std::clamp((target - arc[i]) / (arc[i + 1] - arc[i]), 0.0, 1.0) : 0.0;
    const double x = q == n - 1 ? x1 : xs[i] + a * (xs[i + 1] - xs[i]);
    X.push_back({x, f(x)});
  }
  return X;
}

}  // namespace valveflow::ib
