#include "drivers/Study.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <set>
#include <thread>

#include "amr/Error.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "drivers/StudyTable.h"
#include "drivers/Subprocess.h"
#include "drivers/Summary.h"

namespace valveflow::driver {

namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t") - b + 1));
}

// A directory name for key=value: characters a shell or a file system would trip on become '_', and
// a table instance's brackets go ("structure[1].tension=2" → "structure1.tension=2").
std::string path_safe(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '[' || c == ']') continue;
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) ||
                      std::string_view("._=+-,").find(c) != std::string_view::npos;
    r += keep ? c : '_';
  }
  return r;
}

// The exit code of a run, in words for the status column.
std::string status_of(int code) {
  if (code == 0) return "ok";
  if (code == 2) return "bad input (exit 2)";
  if (code == kNotStarted) return "not started (exit 127)";
  if (code > 128) return fmt::format("killed by signal {}", code - 128);
  return fmt::format("failed (exit {})", code);
}

std::filesystem::path plot_script() {
  if (const char* s = std::getenv("VALVEFLOW_PLOT_SCRIPT")) return s;
  return std::filesystem::path(VALVEFLOW_SOURCE_DIR) / "scripts" / "plot_study.py";
}

std::string today() {
  const std::time_t t = std::time(nullptr);
  char buf[16];
  std::strftime(buf, sizeof buf, "%Y-%m-%d", std::localtime(&t));
  return buf;
}

std::string host() {
  char buf[256] = {};
  ::gethostname(buf, sizeof buf - 1);
  return buf;
}

}  // namespace

std::vector<std::string> split_values(std::string_view list, std::string_view where) {
  std::vector<std::string> values;
  int depth = 0;
  char quote = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= list.size(); ++i) {
    const char c = i < list.size() ? list[i] : ',';
    if (quote) {
      if (c == quote && (quote == '\'' || list[i - 1] != '\\')) quote = 0;
      if (i < list.size()) continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ',' && (depth <= 0 || i == list.size())) {
      std::string v = trim(list.substr(start, i - start));
      if (v.empty())
        throw InputError(
            fmt::format("{}: empty value in the list (values are separated by commas, "
                        "e.g. --vary grid.n=32,64,128)",
                        where));
      values.push_back(std::move(v));
      start = i + 1;
    }
  }
  return values;
}

namespace {

// "key=v1,v2,..." alone; `where` names the whole --vary argument.
StudyAxis parse_one_vary(std::string_view arg, const std::string& where) {
  const auto eq = arg.find('=');
  if (eq == std::string_view::npos)
    throw InputError(fmt::format("{}: expected key=v1,v2,..., e.g. --vary grid.n=32,64,128", where));
  StudyAxis axis{trim(arg.substr(0, eq)), split_values(arg.substr(eq + 1), where), {}};
  if (!find_key(axis.key) && !is_constant_key(axis.key)) {  // a constant's value is checked per run
    const std::string s = suggest_key(axis.key);
    throw InputError(fmt::format("{}: unknown key '{}'{}", where, axis.key,
                                 s.empty() ? std::string(" (`valveflow keys` lists every key)")
                                           : fmt::format(" (did you mean '{}'?)", s)));
  }
  if (axis.key == "output.dir")
    throw InputError(
        fmt::format("{}: the study chooses each run's output.dir (DIR/<key>=<value>); "
                    "give the study's own directory with --out",
                    where));
  return axis;
}

// Splits at the ';' outside brackets and quotes.
std::vector<std::string_view> split_tied(std::string_view arg) {
  std::vector<std::string_view> parts;
  int depth = 0;
  char quote = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i < arg.size(); ++i) {
    const char c = arg[i];
    if (quote) {
      if (c == quote && (quote == '\'' || arg[i - 1] != '\\')) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '[') ++depth;
    if (c == ']') --depth;
    if (c == ';' && depth <= 0) {
      parts.push_back(arg.substr(start, i - start));
      start = i + 1;
    }
  }
  parts.push_back(arg.substr(start));
  return parts;
}

// The key of an axis, then the keys tied to it: the order of the columns and of StudyPoint::values.
void append_keys(const StudyAxis& a, std::vector<std::string>& keys) {
  keys.push_back(a.key);
  for (const auto& w : a.with) keys.push_back(w.key);
}

}  // namespace

StudyAxis parse_vary(std::string_view arg) {
  const std::string where = fmt::format("--vary {}", arg);
  const auto parts = split_tied(arg);
  StudyAxis axis = parse_one_vary(parts[0], where);
  for (std::size_t k = 1; k < parts.size(); ++k) {
    StudyAxis w = parse_one_vary(parts[k], where);
    if (w.values.size() != axis.values.size())
      throw InputError(
          fmt::format("{}: keys varied together need as many values each; '{}' has {} and '{}' has {}", where,
                      axis.key, axis.values.size(), w.key, w.values.size()));
    axis.with.push_back(std::move(w));
  }
  return axis;
}

StudyPlan plan_study(const StudyOptions& options) {
  if (options.vary.empty())
    throw InputError(
        "valveflow study: give at least one --vary key=v1,v2,... (e.g. --vary grid.n=32,64,128)");
  if (options.ranks < 1) throw InputError(fmt::format("--ranks {}: must be at least 1", options.ranks));
  if (options.jobs < 0) throw InputError(fmt::format("--jobs {}: must be at least 1", options.jobs));
  StudyPlan plan;
  plan.scene_file = options.scene_file;
  plan.ranks = options.ranks;
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  plan.jobs = options.jobs > 0 ? options.jobs : std::max(1, cores / options.ranks);

  // The scene with the study's overrides alone first, so that its own errors read as they do for run.
  const Scene base = Scene::load(options.scene_file, options.sets);
  plan.out_dir = options.out_dir.empty()
                     ? std::filesystem::path("out") / (options.scene_file.stem().string() + "_study")
                     : options.out_dir;
  if (std::filesystem::exists(plan.out_dir) && !std::filesystem::is_directory(plan.out_dir))
    throw InputError(
        fmt::format("study directory {} exists and is not a directory; choose another with --out",
                    plan.out_dir.string()));

  std::set<std::string> seen;
  for (const auto& v : options.vary) {
    StudyAxis axis = parse_vary(v);
    std::vector<std::string> keys;
    append_keys(axis, keys);
    for (const auto& k : keys)
      if (!seen.insert(k).second)
        throw InputError(
            fmt::format("--vary {}: key '{}' is varied twice; give all its values in one --vary", v, k));
    // Each value alone (with the values tied to it), so that a bad one is named as such.
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
      std::vector<std::string> o = options.sets;
      o.push_back(axis.key + "=" + axis.values[i]);
      std::string value = axis.values[i];
      for (const auto& w : axis.with) {
        o.push_back(w.key + "=" + w.values[i]);
        value += "; " + w.key + "=" + w.values[i];
      }
      try {
        (void)Scene::load(options.scene_file, o);
      } catch (const InputError& e) {
        throw InputError(fmt::format("--vary {}: value {} is not valid: {}", v, value, e.what()));
      }
    }
    plan.axes.push_back(std::move(axis));
  }
  // Orders are taken along the last key of the table, within groups sharing all the others: a key
  // tied to the last axis would split every group.
  if (!plan.axes.back().with.empty())
    throw InputError(fmt::format(
        "--vary {}: keys varied together must not be the last --vary, along which the orders are taken; "
        "give them first (e.g. --vary \"amr.levels=1,2;amr.refine_boxes=[],[1,0.25,0.25,0.75,0.75]\" "
        "--vary grid.n=32,64)",
        options.vary.back()));

  // The cartesian product, last axis fastest; each combination must make a valid scene too.
  std::vector<std::size_t> index(plan.axes.size(), 0);
  std::set<std::string> names;
  while (true) {
    StudyPoint p;
    p.overrides = options.sets;
    std::vector<std::string> parts;
    auto add = [&](const std::string& key, const std::string& value) {
      p.values.push_back(value);
      p.overrides.push_back(key + "=" + value);
      parts.push_back(path_safe(key + "=" + value));
    };
    for (std::size_t a = 0; a < plan.axes.size(); ++a) {
      add(plan.axes[a].key, plan.axes[a].values[index[a]]);
      for (const auto& w : plan.axes[a].with) add(w.key, w.values[index[a]]);
    }
    p.name = fmt::format("{}", fmt::join(parts, ","));
    if (!names.insert(p.name).second)
      throw InputError(
          fmt::format("study run {}: two runs would share the directory {}; give each value once",
                      fmt::join(p.values, ", "), p.name));
    try {
      p.h = finest_spacing(Scene::load(options.scene_file, p.overrides));
    } catch (const InputError& e) {
      throw InputError(fmt::format("study run {}: {}", p.name, e.what()));
    }
    plan.points.push_back(std::move(p));
    std::size_t a = plan.axes.size();
    while (a > 0 && ++index[a - 1] == plan.axes[a - 1].values.size()) index[--a] = 0;
    if (a == 0) break;
  }
  return plan;
}

int run_study(const StudyPlan& plan, std::FILE* log, std::FILE* out) {
  std::filesystem::create_directories(plan.out_dir);
  const std::filesystem::path exe = self_executable();
  std::vector<Command> commands;
  for (const StudyPoint& p : plan.points) {
    const std::filesystem::path dir = plan.out_dir / p.name;
    std::filesystem::create_directories(dir);
    Command c;
    if (plan.ranks > 1) c.argv = {"mpiexec", "-n", std::to_string(plan.ranks)};
    c.argv.insert(c.argv.end(), {exe.string(), "run", plan.scene_file.string()});
    for (const auto& o : p.overrides) c.argv.insert(c.argv.end(), {"--set", o});
    c.argv.insert(c.argv.end(), {"--out", dir.string()});
    c.log = dir / "run.log";
    commands.push_back(std::move(c));
  }
  std::fprintf(log, "study: %zu runs of %s, %d at a time, %d rank%s each, in %s\n", commands.size(),
               plan.scene_file.c_str(), plan.jobs, plan.ranks, plan.ranks > 1 ? "s" : "",
               plan.out_dir.c_str());
  std::size_t finished = 0;
  const std::vector<int> codes = run_commands(commands, plan.jobs, [&](std::size_t i, int code) {
    std::fprintf(log, "study: [%zu/%zu] %s: %s%s\n", ++finished, commands.size(), plan.points[i].name.c_str(),
                 status_of(code).c_str(),
                 code ? fmt::format(" (see {})", commands[i].log.string()).c_str() : "");
  });

  std::vector<std::string> keys;
  for (const auto& a : plan.axes) append_keys(a, keys);
  StudyTable table(keys);
  for (std::size_t i = 0; i < plan.points.size(); ++i) {
    StudyRow row;
    row.values = plan.points[i].values;
    row.h = plan.points[i].h;
    row.status = status_of(codes[i]);
    // A failed run's summary.json, if any, is a leftover of an earlier study in the same directory.
    if (row.ok()) read_summary(plan.out_dir / plan.points[i].name / "summary.json", row);
    table.add(std::move(row));
  }
  std::vector<std::string> sets;
  for (const auto& o : plan.points.front().overrides) sets.push_back(o);
  sets.resize(sets.size() - keys.size());
  std::vector<std::string> notes = {
      fmt::format("Scene `{}`{}; {} rank{} per run, {} run{} at a time; {}, {}.", plan.scene_file.string(),
                  sets.empty() ? std::string() : fmt::format(" with `--set {}`", fmt::join(sets, " --set ")),
                  plan.ranks, plan.ranks > 1 ? "s" : "", plan.jobs, plan.jobs > 1 ? "s" : "", today(),
                  host()),
      "h is the finest grid spacing, domain extent along x / (grid.n × amr.ratio^(amr.levels − 1)); "
      "wall s is each run's own wall time (runs at once share the cores)."};
  const std::string md = table.markdown("Refinement study", notes);
  write_file_atomically(plan.out_dir / "study.csv", table.csv());
  write_file_atomically(plan.out_dir / "study.md", md);
  std::fputs(md.c_str(), out);

  // The plot is optional: python3 or matplotlib may be missing, and then the tables are all there is.
  Command plot{{plot_python(), plot_script().string(), plan.out_dir.string()}, plan.out_dir / "plot.log"};
  const int rc = run_command(plot);
  if (rc == 0)
    std::fprintf(log, "study: wrote %s/{study.csv, study.md, work_precision.png}\n", plan.out_dir.c_str());
  else if (rc == kNotStarted || rc == 3)
    std::fprintf(log,
                 "study: wrote %s/{study.csv, study.md}; for work_precision.png, `apt-get install "
                 "python3-matplotlib` and run `python3 scripts/plot_study.py %s`\n",
                 plan.out_dir.c_str(), plan.out_dir.c_str());
  else
    std::fprintf(log, "study: wrote %s/{study.csv, study.md}; the plot failed (see %s/plot.log)\n",
                 plan.out_dir.c_str(), plan.out_dir.c_str());
  return table.failures() > 0 ? 1 : 0;
}

}  // namespace valveflow::driver
