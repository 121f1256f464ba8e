#include "drivers/Summary.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "amr/Error.h"

namespace valveflow::driver {

namespace {

// JSON has no inf or nan: those become null.
std::string number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("null"); }

std::string string(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\')
      r += fmt::format("\\{}", c);
    else if (static_cast<unsigned char>(c) < 0x20)
      r += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
    else
      r += c;
  }
  return r + "\"";
}

template <class T>
void upsert(std::vector<std::pair<std::string, T>>& v, const std::string& key, T value) {
  for (auto& [k, x] : v)
    if (k == key) {
      x = std::move(value);
      return;
    }
  v.emplace_back(key, std::move(value));
}

}  // namespace

void Summary::set_error(const std::string& field, ErrorNorms e) { upsert(errors_, field, e); }
void Summary::set_instrument(const std::string& name, double v) { upsert(instruments_, name, v); }
void Summary::set_number(const std::string& key, double v) { upsert(extras_, key, number(v)); }
void Summary::set_string(const std::string& key, std::string v) { upsert(extras_, key, string(v)); }

std::string Summary::json(bool complete) const {
  std::string j = "{\n";
  // A required field: an Error when it was never set, unless the run did not complete (then it is
  // left out).
  const auto put = [&](const auto& field, const char* name, auto&& text) {
    if (!field && complete) throw Error(fmt::format("Summary: the scene's runner did not set '{}'", name));
    if (field) j += fmt::format("  \"{}\": {},\n", name, text(*field));
  };
  const auto plain = [](auto v) { return fmt::format("{}", v); };
  const auto num = [](double v) { return number(v); };
  put(dim_, "dim", plain);
  put(levels_, "levels", plain);
  put(cells_, "cells", plain);
  put(steps_, "steps", plain);
  put(t_end_, "t_end", num);
  put(wall_s_, "wall_s", num);
  if (!errors_.empty()) {
    j += "  \"errors\": {";
    for (std::size_t i = 0; i < errors_.size(); ++i) {
      const auto& [f, e] = errors_[i];
      j += fmt::format("{}{}: {{\"L1\": {}, \"L2\": {}, \"max\": {}}}", i ? ", " : "", string(f),
                       number(e.L1), number(e.L2), number(e.max));
    }
    j += "},\n";
  }
  if (max_div_u_) j += fmt::format("  \"max_div_u\": {},\n", number(*max_div_u_));
  j += "  \"instruments\": {";
  for (std::size_t i = 0; i < instruments_.size(); ++i)
    j +=
        fmt::format("{}{}: {}", i ? ", " : "", string(instruments_[i].first), number(instruments_[i].second));
  j += "},\n";
  for (const auto& [k, v] : extras_) j += fmt::format("  {}: {},\n", string(k), v);
  put(state_digest_, "state_digest", [](const std::string& d) { return string(d); });
  // No trailing comma before the closing brace.
  if (j.size() >= 2 && j[j.size() - 2] == ',') j.erase(j.size() - 2, 1);
  return j + "}\n";
}

void Summary::write(const std::filesystem::path& file) const { write_file_atomically(file, json()); }

void write_file_atomically(const std::filesystem::path& file, const std::string& text) {
  std::filesystem::path tmp = file;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw Error(fmt::format("cannot write {}", tmp.string()));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() && std::fflush(f) == 0;
  if (std::fclose(f) != 0 || !ok) throw Error(fmt::format("writing {} failed (disk full?)", tmp.string()));
  std::error_code ec;
  std::filesystem::rename(tmp, file, ec);
  if (ec) throw Error(fmt::format("cannot rename {} to {}: {}", tmp.string(), file.string(), ec.message()));
}

}  // namespace valveflow::driver
