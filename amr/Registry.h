// Registry<T>: things of one kind by name, thread-safe — what scene files name and C++ adds to
// (boundary models in models/, closed forms in drivers/). `defaults` fills it on first use.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace valveflow {

template <class T>
class Registry {
 public:
  explicit Registry(const std::function<void(std::map<std::string, T>&)>& defaults) { defaults(items_); }

  // Adds or replaces the item of that name.
  void add(const std::string& name, T item) {
    std::lock_guard<std::mutex> lock(mutex_);
    items_[name] = std::move(item);
  }
  // The item of that name into `out`, or false.
  bool find(const std::string& name, T& out) const {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = items_.find(name);
    if (it == items_.end()) return false;
    out = it->second;
    return true;
  }
  // Every item, by name.
  std::vector<T> all() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<T> v;
    for (const auto& [n, i] : items_) v.push_back(i);
    return v;
  }
  std::vector<std::string> names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> v;
    for (const auto& [n, i] : items_) v.push_back(n);
    return v;
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::string, T> items_;
};

}  // namespace valveflow
