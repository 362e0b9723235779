// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/schema_doc.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <stdexcept>

namespace dmpfield {
namespace {

// "1e-09" -> "1e-9", "1e+05" -> "1e5": the exponent without sign padding.
std::string tidy_exponent(const std::string& text) {
  const std::size_t e = text.find('e');
  if (e == std::string::npos) return text;
  std::string mantissa = text.substr(0, e);
  std::string exponent = text.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + sign + exponent;
}

// A table cell: no line breaks, and `|` escaped outside code spans is the caller's concern.
std::string cell(const std::string& text) { return text.empty() ? "–" : text; }

std::string default_cell(const KeyDoc& key) {
  if (key.absent.empty()) {
    if (key.value.empty()) {
      throw std::logic_error("configuration key " + key.name +
                             " has no default value and no absent text");
    }
    return "`" + key.value + "`" + (key.note.empty() ? "" : " (" + key.note + ")");
  }
  if (key.value.empty()) return key.absent;
  return key.absent + "; e.g. `" + key.value + "`";
}

std::string meaning_cell(const KeyDoc& key) {
  std::string text = key.meaning;
  if (!key.condition_key.empty()) {
    text += (text.empty() ? "" : " ") + std::string("(only with `") + key.condition_key + ": " +
            key.condition_value + "`)";
  }
  return text;
}

}  // namespace

TableDoc TableDoc::unconditional() const {
  TableDoc table{name, {}};
  for (const KeyDoc& key : keys) {
    if (key.condition_key.empty()) table.keys.push_back(key);
  }
  return table;
}

TableDoc TableDoc::only(const std::string& key, const std::string& value) const {
  TableDoc table{name + ":" + key + "=" + value, {}};
  for (KeyDoc row : keys) {
    if (row.condition_key != key || row.condition_value != value) continue;
    row.condition_key.clear();
    row.condition_value.clear();
    table.keys.push_back(row);
  }
  return table;
}

std::vector<TableDoc> TableDoc::split(const std::string& key) const {
  std::vector<TableDoc> tables = {unconditional()};
  std::vector<std::string> values;
  for (const KeyDoc& row : keys) {
    if (row.condition_key != key) continue;
    bool seen = false;
    for (const std::string& value : values) seen = seen || value == row.condition_value;
    if (!seen) values.push_back(row.condition_value);
  }
  for (const std::string& value : values) tables.push_back(only(key, value));
  return tables;
}

std::string markdown_table(const TableDoc& table) {
  std::string text =
      "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
  for (const KeyDoc& key : table.keys) {
    if (key.absent.find('`') != std::string::npos || key.note.find('`') != std::string::npos) {
      throw std::logic_error("configuration key " + key.name +
                             ": the absent text and the note hold no code span");
    }
    text += "| `" + key.name + "` | " + cell(key.type) + " | " + cell(key.unit) + " | " +
            default_cell(key) + " | " + key.range + " | " + meaning_cell(key) + " |\n";
  }
  return text;
}

std::string yaml_number(double value) {
  if (!std::isfinite(value)) return "";
  char text[64];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(text, sizeof(text), "%.*g", precision, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  const std::string shortest = tidy_exponent(text);
  if (shortest.find('e') == std::string::npos) return shortest;
  // Without an exponent when that stays short: 1000 rather than 1e3, 1e-9 rather than 0.000000001.
  for (int decimals = 0; decimals <= 17; ++decimals) {
    std::snprintf(text, sizeof(text), "%.*f", decimals, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  const std::string fixed = text;
  return fixed.size() <= 7 ? fixed : shortest;
}

std::string yaml_list(const double* values, int n) {
  if (n == 0) return "";
  std::string text = "[";
  for (int i = 0; i < n; ++i) text += (i == 0 ? "" : ", ") + yaml_number(values[i]);
  return text + "]";
}

int print_schema(const std::string& program, const std::vector<TableDoc>& tables,
                 const std::string& name, std::ostream& out, std::ostream& err) {
  if (name.empty()) {
    for (std::size_t i = 0; i < tables.size(); ++i) {
      out << (i == 0 ? "" : "\n") << "## `" << tables[i].name << "`\n\n"
          << markdown_table(tables[i]);
    }
    return 0;
  }
  std::string names;
  for (const TableDoc& table : tables) {
    if (table.name == name) {
      out << markdown_table(table);
      return 0;
    }
    names += (names.empty() ? "" : ", ") + table.name;
  }
  err << program << ": --print-schema " << name << ": unknown table, expected one of: " << names
      << "\n";
  return 2;
}

}  // namespace dmpfield
