// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The list and accessor helpers of Schema (schema.hpp): how many numbers a list key holds
/// (ListSize), the sizes shared by the lists of one read (ListSizes), the accessor of a nested
/// member (field), and how lists and quaternions are stored and written.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dmpfield/config/config_node.hpp"
#include "dmpfield/config/schema_doc.hpp"

namespace dmpfield {

/// How many numbers a list key holds: any (at least 1, at most max when max > 0), exactly count,
/// or the named size D shared by the lists of a section (given by the caller through ListSizes, or
/// fixed by the first such list that is read; at most max numbers then).
struct ListSize {
  int count = ConfigNode::kAnySize;  ///< exact number of entries, or ConfigNode::kAnySize
  std::string name;                  ///< the shared size's name ("D"), "" for none
  int max = 0;                       ///< most entries when > 0; 0: no bound

  /// At least 1 number, at most max when max > 0.
  static ListSize any(int max = 0) { return {ConfigNode::kAnySize, "", max}; }
  /// Exactly count numbers.
  static ListSize of(int count) { return {count, "", 0}; }
  /// The size called name, shared by the lists of a section; at most max numbers when max > 0.
  static ListSize named(std::string name, int max = 0) {
    return {ConfigNode::kAnySize, std::move(name), max};
  }
};

/// The named list sizes of one read: size and what fixed it, for the messages ("as many as
/// demo.start").
class ListSizes {
 public:
  ListSizes() = default;  ///< no size fixed
  /// One size fixed by the caller: name ("D") is size, because of why (a key path, said in the
  /// messages).
  ListSizes(const std::string& name, int size, std::string why) { set(name, size, std::move(why)); }
  /// Fixes (or replaces) the size called name.
  void set(const std::string& name, int size, std::string why) {
    sizes_[name] = {size, std::move(why)};
  }
  /// The size and its reason, nullptr when not (yet) fixed.
  const std::pair<int, std::string>* find(const std::string& name) const {
    const auto found = sizes_.find(name);
    return found == sizes_.end() ? nullptr : &found->second;
  }

 private:
  std::map<std::string, std::pair<int, std::string>> sizes_;
};

/// field(&Outer::part, &Part::member): the accessor of a member of a member, for a key of a
/// section whose settings nest (dmp.alpha_z is DmpConfig::parameters.alpha_z).
template <class S, class M, class T>
auto field(M S::*outer, T M::*inner) {
  return [outer, inner](S& s) -> T& { return (s.*outer).*inner; };
}

namespace schema_detail {

/// The ranges as the tables write them: "> 0", "[2, 1000]" ("" for any).
std::string range_text(const Range& range);
/// The type column of a list key: "list of D numbers", "list of 3 numbers", "list of numbers".
std::string list_type(const ListSize& size);
/// The range column of a list key: "1 <= D <= 16, each > 0", "at most `max` numbers", "each >= 0".
std::string list_range(const ListSize& size, const Range& range);

/// How a list member is stored (assign) and written in the tables (text, "" when unset): Eigen
/// column vectors here, std::vector<double> and std::optional of either below.
template <class V>
struct ListValue {
  static void assign(V& target, const Eigen::VectorXd& v) { target = v; }  ///< stores v
  /// The tables' text of v.
  static std::string text(const V& v) { return yaml_list(v.data(), static_cast<int>(v.size())); }
};
/// ListValue for std::vector<double>.
template <>
struct ListValue<std::vector<double>> {
  /// Stores v.
  static void assign(std::vector<double>& target, const Eigen::VectorXd& v) {
    target.assign(v.data(), v.data() + v.size());
  }
  /// The tables' text of v.
  static std::string text(const std::vector<double>& v) {
    return yaml_list(v.data(), static_cast<int>(v.size()));
  }
};
/// ListValue for an optional list: set when read, "" when unset.
template <class V>
struct ListValue<std::optional<V>> {
  /// Sets target and stores v in it.
  static void assign(std::optional<V>& target, const Eigen::VectorXd& v) {
    target.emplace();
    ListValue<V>::assign(*target, v);
  }
  /// The tables' text of v, "" when unset.
  static std::string text(const std::optional<V>& v) { return v ? ListValue<V>::text(*v) : ""; }
};

/// A quaternion as the tables write it: [w, x, y, z].
inline std::string quaternion_text(const Eigen::Quaterniond& q) {
  const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  return yaml_list(wxyz, 4);
}
/// As above; "" when unset.
inline std::string quaternion_text(const std::optional<Eigen::Quaterniond>& q) {
  return q ? quaternion_text(*q) : "";
}

}  // namespace schema_detail

}  // namespace dmpfield
