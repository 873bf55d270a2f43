#pragma once

// Params: the fixed-capacity set of named parameters a behavior node or a monitored condition
// carries (library params merged with the OP task's params). Parsed once when a hierarchy is
// built; behaviors copy what they need into typed members in Configure().

#include <array>
#include <cmath>
#include <optional>
#include <string_view>

#include "core/capacities.h"
#include "core/fixed_string.h"

namespace dbhg::core {

struct Param {
  ShortName name;
  bool is_text = false;
  double value = 0.0;
  ShortName text;
};

class Params {
 public:
  static constexpr int kCapacity = kMaxNodeParams;

  void Clear() noexcept { size_ = 0; }
  /// @return false when full, the name is too long, or the name is already present.
  bool AddNumber(std::string_view name, double value) noexcept {
    Param* p = Append(name);
    if (p == nullptr) return false;
    p->is_text = false;
    p->value = value;
    return true;
  }
  bool AddText(std::string_view name, std::string_view text) noexcept {
    Param* p = Append(name);
    if (p == nullptr) return false;
    p->is_text = true;
    if (!p->text.Assign(text)) {
      --size_;
      return false;
    }
    return true;
  }

  const Param* Find(std::string_view name) const noexcept {
    for (int i = 0; i < size_; ++i) {
      if (items_[i].name == name) return &items_[i];
    }
    return nullptr;
  }
  std::optional<double> Number(std::string_view name) const noexcept {
    const Param* p = Find(name);
    if (p == nullptr || p->is_text) return std::nullopt;
    return p->value;
  }
  double NumberOr(std::string_view name, double fallback) const noexcept {
    return Number(name).value_or(fallback);
  }
  std::optional<std::string_view> Text(std::string_view name) const noexcept {
    const Param* p = Find(name);
    if (p == nullptr || !p->is_text) return std::nullopt;
    return p->text.view();
  }

  int size() const noexcept { return size_; }
  const Param& operator[](int i) const noexcept { return items_[i]; }
  /// True when every numeric value is finite.
  bool AllFinite() const noexcept {
    for (int i = 0; i < size_; ++i) {
      if (!items_[i].is_text && !std::isfinite(items_[i].value)) return false;
    }
    return true;
  }

 private:
  Param* Append(std::string_view name) noexcept {
    if (size_ >= kCapacity || name.empty() || Find(name) != nullptr) return nullptr;
    Param& p = items_[size_];
    if (!p.name.Assign(name)) return nullptr;
    ++size_;
    return &p;
  }
  std::array<Param, kCapacity> items_{};
  int size_ = 0;
};

}  // namespace dbhg::core
