#include "ib/StructureFile.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "amr/Comm.h"
#include "amr/Error.h"
#include "amr/Hdf5.h"

namespace valveflow::ib {

namespace fs = std::filesystem;

namespace {

// Entries and their widths (values per item); the count of items is N, M, B, T or A.
struct Entry {
  const char* name;
  char count;  // 'N' nodes, 'M' springs, 'B' beams, 'T' targets, 'A' anchors
  int width;   // 0: D
};
const Entry kEntries[] = {
    {"X", 'N', 0},
    {"spring.a", 'M', 1},
    {"spring.b", 'M', 1},
    {"spring.k", 'M', 1},
    {"spring.rest", 'M', 1},
    {"spring.ref", 'M', 1},
    {"spring.law", 'M', 1},
    {"spring.p", 'M', kMaxLawParams},
    {"spring.family", 'M', 1},
    {"beam.nodes", 'B', 3},
    {"beam.k", 'B', 1},
    {"beam.C", 'B', 0},
    {"beam.family", 'B', 1},
    {"target.node", 'T', 1},
    {"target.k", 'T', 1},
    {"target.damping", 'T', 1},
    {"target.X0", 'T', 0},
    {"anchor", 'A', 1},
};

}  // namespace

template <int D>
StructureRecord structure_record(const Structure<D>& s) {
  StructureRecord r;
  for (const auto& x : s.X) r["X"].insert(r["X"].end(), x.begin(), x.end());
  for (const Entry& e : kEntries) r[e.name];  // every entry present, empty ones too
  for (const Spring& sp : s.springs) {
    r["spring.a"].push_back(sp.a);
    r["spring.b"].push_back(sp.b);
    r["spring.k"].push_back(sp.k);
    r["spring.rest"].push_back(sp.rest);
    r["spring.ref"].push_back(sp.ref);
    r["spring.law"].push_back(sp.law);
    r["spring.p"].insert(r["spring.p"].end(), sp.p.begin(), sp.p.end());
    r["spring.family"].push_back(sp.family);
  }
  for (const Beam<D>& b : s.beams) {
    for (int q : {b.prev, b.mid, b.next}) r["beam.nodes"].push_back(q);
    r["beam.k"].push_back(b.k);
    r["beam.C"].insert(r["beam.C"].end(), b.C.begin(), b.C.end());
    r["beam.family"].push_back(b.family);
  }
  for (const Target<D>& t : s.targets) {
    r["target.node"].push_back(t.node);
    r["target.k"].push_back(t.k);
    r["target.damping"].push_back(t.damping);
    r["target.X0"].insert(r["target.X0"].end(), t.X0.begin(), t.X0.end());
  }
  for (int a : s.anchors) r["anchor"].push_back(a);
  for (const auto& [n, nodes] : s.sets) r["set." + n].assign(nodes.begin(), nodes.end());
  return r;
}

template <int D>
Structure<D> structure_from_record(const StructureRecord& r, const std::string& name,
                                   const std::vector<std::string>& families, const std::string& where) {
  const auto get = [&](const char* e) -> const std::vector<double>& {
    const auto it = r.find(e);
    if (it == r.end()) throw InputError(fmt::format("{}: structure '{}' has no entry '{}'", where, name, e));
    return it->second;
  };
  const auto count = [&](char c) -> std::size_t {
    switch (c) {
      case 'N':
        return get("X").size() / D;
      case 'M':
        return get("spring.a").size();
      case 'B':
        return get("beam.k").size();
      case 'T':
        return get("target.node").size();
      default:
        return get("anchor").size();
    }
  };
  for (const Entry& e : kEntries) {
    const std::size_t w = e.width == 0 ? D : static_cast<std::size_t>(e.width);
    if (get(e.name).size() != count(e.count) * w || (e.count == 'N' && get(e.name).size() % D != 0))
      throw InputError(fmt::format("{}: structure '{}': entry '{}' holds {} values, expected {} × {}", where,
                                   name, e.name, get(e.name).size(), count(e.count), w));
  }
  const auto whole = [&](double v, const char* e) {
    if (v != std::floor(v) || !std::isfinite(v) || std::abs(v) > 2e9)
      throw InputError(
          fmt::format("{}: structure '{}': entry '{}' holds {}, not a whole number", where, name, e, v));
    return static_cast<int>(v);
  };
  Structure<D> s;
  s.name = name;
  s.families = families.empty() ? std::vector<std::string>{"fibers"} : families;
  const auto& X = get("X");
  for (std::size_t q = 0; q < X.size() / D; ++q) {
    Vec<D> x{};
    for (int d = 0; d < D; ++d) x[d] = X[q * D + d];
    s.X.push_back(x);
  }
  for (std::size_t m = 0; m < count('M'); ++m) {
    Spring sp;
    sp.a = whole(get("spring.a")[m], "spring.a");
    sp.b = whole(get("spring.b")[m], "spring.b");
    sp.k = get("spring.k")[m];
    sp.rest = get("spring.rest")[m];
    sp.ref = get("spring.ref")[m];
    sp.law = whole(get("spring.law")[m], "spring.law");
    for (int j = 0; j < kMaxLawParams; ++j) sp.p[j] = get("spring.p")[m * kMaxLawParams + j];
    sp.family = whole(get("spring.family")[m], "spring.family");
    s.springs.push_back(sp);
  }
  for (std::size_t b = 0; b < count('B'); ++b) {
    Beam<D> bm;
    bm.prev = whole(get("beam.nodes")[3 * b], "beam.nodes");
    bm.mid = whole(get("beam.nodes")[3 * b + 1], "beam.nodes");
    bm.next = whole(get("beam.nodes")[3 * b + 2], "beam.nodes");
    bm.k = get("beam.k")[b];
    for (int d = 0; d < D; ++d) bm.C[d] = get("beam.C")[b * D + d];
    bm.family = whole(get("beam.family")[b], "beam.family");
    s.beams.push_back(bm);
  }
  for (std::size_t t = 0; t < count('T'); ++t) {
    Target<D> g;
    g.node = whole(get("target.node")[t], "target.node");
    g.k = get("target.k")[t];
    g.damping = get("target.damping")[t];
    for (int d = 0; d < D; ++d) g.X0[d] = get("target.X0")[t * D + d];
    s.targets.push_back(g);
  }
  for (double a : get("anchor")) s.anchors.push_back(whole(a, "anchor"));
  for (const auto& [e, v] : r)
    if (e.compare(0, 4, "set.") == 0) {
      std::vector<int> nodes;
      for (double q : v) nodes.push_back(whole(q, e.c_str()));
      s.add_to_set(e.substr(4), nodes);  // sorted, each once
    }
  try {
    s.check();
  } catch (const InputError& e) {
    throw InputError(fmt::format("{}: {}", where, e.what()));
  }
  return s;
}

template <int D>
void write_structure_file(const fs::path& file, const Structure<D>& s) {
  const StructureRecord r = structure_record(s);
  const std::string tmp = file.string() + ".tmp";
  {
    amr::h5::File f = amr::h5::create_file(tmp, Comm::self());
    amr::h5::write_attr(f, "format", std::string(kStructureFormat));
    amr::h5::write_attr(f, "version", kStructureVersion);
    amr::h5::write_attr(f, "dim", D);
    amr::h5::write_attr(f, "name", s.name);
    std::string fam;
    for (const auto& x : s.families) fam += x + "\n";
    amr::h5::write_attr(f, "families", fam);
    std::string sets;
    for (const auto& [n, nodes] : s.sets) sets += n + "\n";
    amr::h5::write_attr(f, "sets", sets);
    for (const Entry& e : kEntries) {
      const auto& v = r.at(e.name);
      const hsize_t w = e.width == 0 ? D : static_cast<hsize_t>(e.width);
      amr::h5::write_vector(f, e.name, v, {v.size() / w, w}, true);
    }
    for (const auto& [n, nodes] : s.sets) {
      const auto& v = r.at("set." + n);
      amr::h5::write_vector(f, "set." + n, v, {v.size(), 1}, true);
    }
  }
  fs::rename(tmp, file);
}

template <int D>
Structure<D> read_structure_file(const fs::path& file) {
  if (!fs::exists(file)) throw InputError(fmt::format("{}: cannot read the structure file", file.string()));
  const amr::h5::QuietHdf5 quiet;
  amr::h5::File f;
  try {
    f = amr::h5::open_file_serial(file.string());
  } catch (const std::exception&) {
    throw InputError(fmt::format("{}: not an HDF5 file", file.string()));
  }
  const auto attr = [&](const char* a) {
    if (!amr::h5::has_attr(f, a))
      throw InputError(
          fmt::format("{}: not a {} file (no attribute '{}')", file.string(), kStructureFormat, a));
  };
  attr("format");
  if (amr::h5::read_attr_string(f, "format") != kStructureFormat)
    throw InputError(fmt::format("{}: format '{}', not {}", file.string(),
                                 amr::h5::read_attr_string(f, "format"), kStructureFormat));
  attr("version");
  if (amr::h5::read_attr_int(f, "version") != kStructureVersion)
    throw InputError(fmt::format("{}: version {} of the structure format; this build reads version {}",
                                 file.string(), amr::h5::read_attr_int(f, "version"), kStructureVersion));
  attr("dim");
  if (amr::h5::read_attr_int(f, "dim") != D)
    throw InputError(fmt::format("{}: a {}D structure; this scene is {}D", file.string(),
                                 amr::h5::read_attr_int(f, "dim"), D));
  attr("name");
  attr("families");
  std::vector<std::string> families;
  std::istringstream fam(amr::h5::read_attr_string(f, "families"));
  for (std::string line; std::getline(fam, line);)
    if (!line.empty()) families.push_back(line);
  StructureRecord r;
  for (const Entry& e : kEntries) {
    if (!amr::h5::exists(f, e.name))
      throw InputError(fmt::format("{}: the structure file has no dataset '{}'", file.string(), e.name));
    r[e.name] = amr::h5::read_vector<double>(f, e.name);
  }
  if (amr::h5::has_attr(f, "sets")) {
    std::istringstream sets(amr::h5::read_attr_string(f, "sets"));
    for (std::string line; std::getline(sets, line);) {
      if (line.empty()) continue;
      const std::string e = "set." + line;
      if (!amr::h5::exists(f, e))
        throw InputError(fmt::format("{}: the structure file names node set '{}' but has no dataset '{}'",
                                     file.string(), line, e));
      r[e] = amr::h5::read_vector<double>(f, e);
    }
  }
  return structure_from_record<D>(r, amr::h5::read_attr_string(f, "name"), families, file.string());
}

#define VALVEFLOW_INSTANTIATE(D)                                                                       \
  template StructureRecord structure_record<D>(const Structure<D>&);                                   \
  template Structure<D> structure_from_record<D>(const StructureRecord&, const std::string&,           \
                                                 const std::vector<std::string>&, const std::string&); \
  template void write_structure_file<D>(const fs::path&, const Structure<D>&);                         \
  template Structure<D> read_structure_file<D>(const fs::path&);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::ib
