#include "ib/IbamrFiles.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "amr/Error.h"

namespace valveflow::ib {

namespace fs = std::filesystem;

namespace {

// The data lines of a file (comments and blank lines dropped), with their line numbers; the first is
// the count.
struct Lines {
  fs::path file;
  std::vector<std::pair<int, std::vector<std::string>>> rows;  // line number, fields
  std::vector<std::string> families;  // per row, NAME of a "# family=NAME" comment, or ""

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", file.string(), line, what));
  }
};

Lines read_lines(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(fmt::format("{}: cannot read the structure file", file.string()));
  Lines out{file, {}, {}};
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const auto cut = line.find_first_of("!#%");
    std::string family;
    if (cut != std::string::npos) {
      const auto at = line.find("family=", cut);
      if (at != std::string::npos) {
        std::istringstream c(line.substr(at + 7));
        c >> family;
      }
      line.erase(cut);
    }
    std::istringstream s(line);
    std::vector<std::string> f;
    for (std::string w; s >> w;) f.push_back(w);
    if (!f.empty()) {
      out.rows.emplace_back(n, std::move(f));
      out.families.push_back(family);
    }
  }
  return out;
}

double number(const Lines& L, int line, const std::string& w, const char* what) {
  char* end = nullptr;
  const double v = std::strtod(w.c_str(), &end);
  if (w.empty() || *end != '\0' || !std::isfinite(v))
    L.fail(line, fmt::format("{} '{}' is not a number", what, w));
  return v;
}

int index(const Lines& L, int line, const std::string& w, int n, const char* what) {
  char* end = nullptr;
  const long v = std::strtol(w.c_str(), &end, 10);
  if (w.empty() || *end != '\0') L.fail(line, fmt::format("{} '{}' is not a whole number", what, w));
  if (v < 0 || v >= n)
    L.fail(line, fmt::format("{} {} is out of range: the structure has nodes 0 to {} (indices are 0-based)",
                             what, v, n - 1));
  return static_cast<int>(v);
}

// The entries after the count line: exactly `count` of them. Returns the count.
int entries(const Lines& L) {
  if (L.rows.empty()) L.fail(1, "the file is empty: the first line must hold the number of entries");
  const auto& [line, f] = L.rows.front();
  char* end = nullptr;
  const long n = std::strtol(f[0].c_str(), &end, 10);
  if (f.size() != 1 || *end != '\0' || n < 0)
    L.fail(line, "the first line must hold the number of entries alone, a whole number ≥ 0");
  const auto have = static_cast<long>(L.rows.size()) - 1;
  if (have != n)
    L.fail(have < n ? L.rows.back().first : L.rows[static_cast<std::size_t>(n) + 1].first,
           fmt::format("the first line says {} entries, the file has {}", n, have));
  return static_cast<int>(n);
}

void need(const Lines& L, int line, const std::vector<std::string>& f, std::size_t lo, std::size_t hi,
          const char* form) {
  if (f.size() < lo || f.size() > hi)
    L.fail(line, fmt::format("expected {}, found {} field(s)", form, f.size()));
}

}  // namespace

template <int D>
Structure<D> read_ibamr_structure(const fs::path& base, const std::string& name) {
  Structure<D> s;
  s.name = name;
  const auto with = [&](const char* ext) { return fs::path(base.string() + ext); };
  {
    const Lines L = read_lines(with(".vertex"));
    const int n = entries(L);
    for (int k = 1; k <= n; ++k) {
      const auto& [line, f] = L.rows[k];
      need(L, line, f, D, D, D == 2 ? "2 coordinates x y" : "3 coordinates x y z");
      Vec<D> x{};
      for (int d = 0; d < D; ++d) x[d] = number(L, line, f[d], "coordinate");
      s.X.push_back(x);
    }
  }
  const int n = s.size();
  if (fs::exists(with(".spring"))) {
    const Lines L = read_lines(with(".spring"));
    const int m = entries(L);
    std::set<std::pair<int, int>> seen;
    for (int k = 1; k <= m; ++k) {
      const auto& [line, f] = L.rows[k];
      need(L, line, f, 4, 5 + kMaxLawParams, "a b stiffness rest_length [law [parameters]]");
      Spring sp;
      sp.a = index(L, line, f[0], n, "node");
      sp.b = index(L, line, f[1], n, "node");
      sp.k = number(L, line, f[2], "stiffness");
      sp.rest = number(L, line, f[3], "rest length");
      if (sp.a == sp.b) L.fail(line, fmt::format("the spring joins node {} to itself", sp.a));
      if (!(sp.k > 0)) L.fail(line, fmt::format("the stiffness must be positive, found {}", sp.k));
      if (sp.rest < 0) L.fail(line, fmt::format("the rest length must be ≥ 0, found {}", sp.rest));
      if (f.size() > 4) {
        const double law = number(L, line, f[4], "law index");
        if (law != std::floor(law) || !has_spring_law(static_cast<int>(law)))
          L.fail(line, fmt::format("spring law {} is not known; the laws are {}", f[4], known_spring_laws()));
        sp.law = static_cast<int>(law);
        const SpringLaw& sl = spring_law(sp.law);
        if (f.size() - 5 != static_cast<std::size_t>(sl.params))
          L.fail(line, fmt::format("spring law {} ({}) takes {} parameter(s), found {}", sp.law, sl.name,
                                   sl.params, f.size() - 5));
        for (int j = 0; j < sl.params; ++j) sp.p[j] = number(L, line, f[5 + j], "law parameter");
        if (sl.check)
          if (const std::string why = sl.check(sp.k, sp.rest, sp.p.data()); !why.empty()) L.fail(line, why);
      }
      if (!seen.insert(std::minmax(sp.a, sp.b)).second)
        L.fail(line, fmt::format("the spring between nodes {} and {} is listed twice", sp.a, sp.b));
      if (!L.families[static_cast<std::size_t>(k)].empty())
        sp.family = s.family(L.families[static_cast<std::size_t>(k)]);
      s.springs.push_back(sp);
    }
  }
  if (fs::exists(with(".beam"))) {
    const Lines L = read_lines(with(".beam"));
    const int m = entries(L);
    std::set<int> mids;
    for (int k = 1; k <= m; ++k) {
      const auto& [line, f] = L.rows[k];
      need(L, line, f, 4, 4 + D,
           D == 2 ? "prev mid next stiffness [curvature x y]" : "prev mid next stiffness [curvature x y z]");
      if (f.size() != 4 && f.size() != 4 + D)
        L.fail(line, fmt::format("the reference curvature has {} components, found {}", D, f.size() - 4));
      Beam<D> b;
      b.prev = index(L, line, f[0], n, "node");
      b.mid = index(L, line, f[1], n, "node");
      b.next = index(L, line, f[2], n, "node");
      b.k = number(L, line, f[3], "stiffness");
      if (b.prev == b.mid || b.mid == b.next || b.prev == b.next)
        L.fail(line,
               fmt::format("a beam needs three different nodes, found {} {} {}", b.prev, b.mid, b.next));
      if (!(b.k > 0)) L.fail(line, fmt::format("the stiffness must be positive, found {}", b.k));
      if (f.size() == 4 + D)
        for (int d = 0; d < D; ++d) b.C[d] = number(L, line, f[4 + d], "curvature");
      if (!mids.insert(b.mid).second) L.fail(line, fmt::format("node {} is the middle of two beams", b.mid));
      if (!L.families[static_cast<std::size_t>(k)].empty())
        b.family = s.family(L.families[static_cast<std::size_t>(k)]);
      s.beams.push_back(b);
    }
  }
  // Families named in the files' comments: the default "fibers" goes when nothing is left in it.
  if (s.families.size() > 1) {
    bool used = false;
    for (const Spring& sp : s.springs) used = used || sp.family == 0;
    for (const Beam<D>& b : s.beams) used = used || b.family == 0;
    if (!used) {
      s.families.erase(s.families.begin());
      for (Spring& sp : s.springs) --sp.family;
      for (Beam<D>& b : s.beams) --b.family;
    }
  }
  std::set<int> pinned;
  if (fs::exists(with(".target"))) {
    const Lines L = read_lines(with(".target"));
    const int m = entries(L);
    for (int k = 1; k <= m; ++k) {
      const auto& [line, f] = L.rows[k];
      need(L, line, f, 2, 3, "node stiffness [damping]");
      Target<D> t;
      t.node = index(L, line, f[0], n, "node");
      t.k = number(L, line, f[1], "stiffness");
      if (!(t.k > 0)) L.fail(line, fmt::format("the stiffness must be positive, found {}", t.k));
      if (f.size() == 3) t.damping = number(L, line, f[2], "damping");
      if (t.damping < 0) L.fail(line, fmt::format("the damping must be ≥ 0, found {}", t.damping));
      if (!pinned.insert(t.node).second) L.fail(line, fmt::format("node {} is a target twice", t.node));
      t.X0 = s.X[t.node];
      s.targets.push_back(t);
    }
  }
  if (fs::exists(with(".anchor"))) {
    const Lines L = read_lines(with(".anchor"));
    const int m = entries(L);
    std::set<int> anchored;
    for (int k = 1; k <= m; ++k) {
      const auto& [line, f] = L.rows[k];
      need(L, line, f, 1, 1, "one node index");
      const int a = index(L, line, f[0], n, "node");
      if (!anchored.insert(a).second) L.fail(line, fmt::format("node {} is anchored twice", a));
      s.anchors.push_back(a);
    }
  }
  return s;
}

template <int D>
void check_inside(const Structure<D>& s, const amr::Geometry<D>& g) {
  std::vector<char> anchored(static_cast<std::size_t>(s.size()), 0);
  for (int a : s.anchors) anchored[static_cast<std::size_t>(a)] = 1;
  for (int q = 0; q < s.size(); ++q)
    for (int d = 0; d < D; ++d) {
      if (g.periodic[d]) continue;
      if (s.X[q][d] < g.prob_lo[d] || s.X[q][d] > g.prob_hi[d])
        throw InputError(fmt::format("structure '{}': node {} at {} = {} is outside the domain [{}, {}]",
                                     s.name, q, "xyz"[d], s.X[q][d], g.prob_lo[d], g.prob_hi[d]));
      // A node on a wall that moves leaves the domain in the first step: on a wall, only anchors.
      if (!anchored[static_cast<std::size_t>(q)] && (s.X[q][d] == g.prob_lo[d] || s.X[q][d] == g.prob_hi[d]))
        throw InputError(fmt::format(
            "structure '{}': node {} lies on the wall {} = {}; a node on a wall must be an anchor (it would "
            "leave the domain in the first step): anchor it, or move the structure inside",
            s.name, q, "xyz"[d], s.X[q][d]));
    }
}

template <int D>
void write_ibamr_structure(const fs::path& base, const Structure<D>& s) {
  const auto fail = [&](const std::string& why) {
    throw InputError(fmt::format("structure '{}' cannot be written as IBAMR's files {}.*: {}", s.name,
                                 base.string(), why));
  };
  // Springs between the same two nodes become one (IBAMR's files and our reader list a pair once):
  // with the same law, rest length and parameters, a tension linear in k (laws 0, 1, 2) adds.
  std::vector<Spring> springs;
  std::map<std::pair<int, int>, std::size_t> pair_of;
  for (const Spring& sp : s.springs) {
    const auto key = std::minmax(sp.a, sp.b);
    const auto it = pair_of.find(key);
    if (it == pair_of.end()) {
      pair_of[key] = springs.size();
      springs.push_back(sp);
      continue;
    }
    Spring& o = springs[it->second];
    // (Of two families, the first's: the mitral chords' links along the radial fibers count as radial.)
    if (o.law != sp.law || o.rest != sp.rest || o.p != sp.p || sp.law > 2)
      fail(fmt::format("two springs join nodes {} and {} with other laws or rest lengths", sp.a, sp.b));
    o.k += sp.k;
  }
  std::set<int> mids;
  for (const Beam<D>& b : s.beams)
    if (!mids.insert(b.mid).second) fail(fmt::format("node {} is the middle of two beams", b.mid));
  for (const Target<D>& t : s.targets)
    if (t.X0 != s.X[static_cast<std::size_t>(t.node)])
      fail(
          fmt::format("target {} is not at its node's position (IBAMR's targets are at the vertices); "
                      "write valveflow's structure file instead",
                      t.node));
  // Files of an earlier write that this structure has no part for go (a reader takes any that exist).
  for (const auto& [ext, has] : std::vector<std::pair<const char*, bool>>{{".spring", !springs.empty()},
                                                                          {".beam", !s.beams.empty()},
                                                                          {".target", !s.targets.empty()},
                                                                          {".anchor", !s.anchors.empty()}})
    if (!has) fs::remove(base.string() + ext);
  const auto open = [&](const char* ext) {
    std::ofstream f(base.string() + ext);
    if (!f) throw InputError(fmt::format("{}{}: cannot write", base.string(), ext));
    f.precision(17);
    return f;
  };
  {
    auto f = open(".vertex");
    f << s.X.size() << "\n";
    for (const auto& x : s.X) {
      for (int d = 0; d < D; ++d) f << (d ? " " : "") << x[d];
      f << "\n";
    }
  }
  if (!springs.empty()) {
    auto f = open(".spring");
    f << springs.size() << "\n";
    for (const Spring& sp : springs) {
      f << sp.a << " " << sp.b << " " << sp.k << " " << sp.rest;
      if (sp.law != 0) {
        f << " " << sp.law;
        for (int j = 0; j < spring_law(sp.law).params; ++j) f << " " << sp.p[static_cast<std::size_t>(j)];
      }
      f << " # family=" << s.families[static_cast<std::size_t>(sp.family)] << "\n";
    }
  }
  if (!s.beams.empty()) {
    auto f = open(".beam");
    f << s.beams.size() << "\n";
    for (const Beam<D>& b : s.beams) {
      f << b.prev << " " << b.mid << " " << b.next << " " << b.k;
      for (int d = 0; d < D; ++d) f << " " << b.C[d];
      f << " # family=" << s.families[static_cast<std::size_t>(b.family)] << "\n";
    }
  }
  if (!s.targets.empty()) {
    auto f = open(".target");
    f << s.targets.size() << "\n";
    for (const Target<D>& t : s.targets) f << t.node << " " << t.k << " " << t.damping << "\n";
  }
  if (!s.anchors.empty()) {
    auto f = open(".anchor");
    f << s.anchors.size() << "\n";
    for (int a : s.anchors) f << a << "\n";
  }
}

template void write_ibamr_structure<2>(const fs::path&, const Structure<2>&);
template void write_ibamr_structure<3>(const fs::path&, const Structure<3>&);
template Structure<2> read_ibamr_structure<2>(const fs::path&, const std::string&);
template Structure<3> read_ibamr_structure<3>(const fs::path&, const std::string&);
template void check_inside<2>(const Structure<2>&, const amr::Geometry<2>&);
template void check_inside<3>(const Structure<3>&, const amr::Geometry<3>&);

}  // namespace valveflow::ib
