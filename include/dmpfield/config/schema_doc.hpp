// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// The documentation of a configuration section as the Schema that reads it declares it: one row
/// per key (name, type, unit, default, range, meaning), rendered as the Markdown tables of
/// config/README.md and printed by the programs' `--print-schema`.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace dmpfield {

/// One key of a section, as a row of config/README.md. All text is Markdown.
struct KeyDoc {
  std::string name;  ///< the key as written in the file
  std::string type;  ///< "number", "list of D numbers", "`a` \| `b`", "map", ...
  std::string unit;  ///< "" is shown as "–"
  /// YAML text of a valid value: the default when `absent` is empty, else an example ("" for a
  /// map or a list of maps, whose keys are in their own table).
  std::string value;
  /// What leaving the key out means when that is not a value: "required", "zeros", "the
  /// demonstration's y(0)". Empty when the key's default is `value`.
  std::string absent;
  std::string note;     ///< said after a default value: "`0` (3 tau + 10)"
  std::string range;    ///< "> 0", "[2, 1000]", "each >= 0", "" for none
  std::string meaning;  ///< what the key does, one sentence or phrase
  /// The key is allowed only when the choice condition_key has the value condition_value.
  std::string condition_key;
  std::string condition_value;  ///< see condition_key
};

/// The keys of one section (a map, or each entry of a list of maps), in declaration order.
struct TableDoc {
  /// "dmp", "planner.arm_avoidance", "top" for a file's top level; "demo:type=sine" for the keys
  /// that one value of a choice allows (see only()).
  std::string name;
  std::vector<KeyDoc> keys;  ///< one row per key, in declaration order

  /// The keys without a condition (named as this table).
  TableDoc unconditional() const;
  /// The keys allowed only when `key` is `value`, without their condition, named
  /// "`name`:`key`=`value`".
  TableDoc only(const std::string& key, const std::string& value) const;
  /// unconditional() followed by only(key, value) for each value of key's conditions, in order.
  std::vector<TableDoc> split(const std::string& key) const;
};

/// The table as GitHub Markdown: a header row and one row per key (columns key, type, unit,
/// default, range, meaning). The default column holds exactly one `code span`, a valid YAML value
/// (the default, or an example after "e.g."), except for maps and lists of maps, whose keys are in
/// the table named after them. A conditional key's meaning ends "(only with `key: value`)".
std::string markdown_table(const TableDoc& table);

/// Shortest text that reads back as exactly value ("25", "0.005", "1e-9", "1e5"); "" for NaN.
std::string yaml_number(double value);
/// "[a, b, c]" with yaml_number entries; "" when n is 0.
std::string yaml_list(const double* values, int n);

/// What `PROGRAM --print-schema [NAME]` prints: without a name every table, each under a heading
/// "## `name`"; with a name that table alone (the text of config/README.md's generated region).
/// Returns the exit code: 0, or 2 with one line on err for an unknown name.
int print_schema(const std::string& program, const std::vector<TableDoc>& tables,
                 const std::string& name, std::ostream& out, std::ostream& err);

}  // namespace dmpfield
