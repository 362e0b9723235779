// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/config/schema.hpp"

namespace dmpfield::schema_detail {

std::string range_text(const Range& range) {
  std::string text = range.describe();  // " > 0", " in [2, 1000]"
  if (!text.empty() && text[0] == ' ') text.erase(0, 1);
  if (text.rfind("in ", 0) == 0) text.erase(0, 3);
  return text;
}

std::string list_type(const ListSize& size) {
  if (!size.name.empty()) return "list of " + size.name + " numbers";
  if (size.count == 1) return "list of 1 number";
  if (size.count > 1) return "list of " + std::to_string(size.count) + " numbers";
  return "list of numbers";
}

std::string list_range(const ListSize& size, const Range& range) {
  std::string text;
  if (size.max > 0) {
    text = size.name.empty() ? "at most " + std::to_string(size.max) + " numbers"
                             : "1 <= " + size.name + " <= " + std::to_string(size.max);
  }
  const std::string each = range_text(range);
  if (!each.empty()) text += (text.empty() ? "each " : ", each ") + each;
  return text;
}

}  // namespace dmpfield::schema_detail
