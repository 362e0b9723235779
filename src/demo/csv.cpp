// SPDX-License-Identifier: BSD-3-Clause
#include "dmpfield/demo/csv.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace dmpfield {
namespace {

struct Table {
  std::vector<double> t;
  std::vector<std::vector<double>> rows;  // the values after t
};

[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  std::ostringstream message;
  message << path << ":" << line << ": " << what;
  throw std::runtime_error(message.str());
}

bool parse_number(const std::string& field, double& value) {
  const char* begin = field.c_str();
  while (*begin == ' ' || *begin == '\t') ++begin;
  char* end = nullptr;
  value = std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end == ' ' || *end == '\t' || *end == '\r') ++end;
  return *end == '\0';
}

Table read_table(const std::string& path, int expected_columns /* 0: any >= 2 */) {
  std::ifstream file(path);
  if (!file) fail(path, 0, "cannot open the demonstration file");
  Table table;
  std::string text;
  int line = 0;
  size_t columns = 0;
  while (std::getline(file, text)) {
    ++line;
    if (text.empty() || text == "\r" || text[0] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream stream(text);
    std::string field;
    while (std::getline(stream, field, ',')) fields.push_back(field);
    std::vector<double> values(fields.size());
    bool numeric = true;
    for (size_t i = 0; i < fields.size(); ++i)
      numeric = numeric && parse_number(fields[i], values[i]);
    if (!numeric) {
      if (table.t.empty() && columns == 0) {
        columns = fields.size();  // header row
        continue;
      }
      fail(path, line, "expected numbers separated by commas, got \"" + text + "\"");
    }
    if (columns == 0) columns = fields.size();
    if (fields.size() != columns) {
      std::ostringstream what;
      what << fields.size() << " columns, expected " << columns << " as in the first row";
      fail(path, line, what.str());
    }
    if (expected_columns > 0 && static_cast<int>(columns) != expected_columns) {
      std::ostringstream what;
      what << columns << " columns, expected " << expected_columns << " (t, qw, qx, qy, qz)";
      fail(path, line, what.str());
    }
    if (columns < 2) fail(path, line, "expected at least two columns: t, y1");
    for (size_t i = 0; i < values.size(); ++i) {
      if (!std::isfinite(values[i])) fail(path, line, "value " + fields[i] + " is not finite");
    }
    if (!table.t.empty() && !(values[0] > table.t.back())) {
      fail(path, line, "time " + fields[0] + " does not increase");
    }
    table.t.push_back(values[0]);
    table.rows.emplace_back(values.begin() + 1, values.end());
  }
  if (table.t.size() < 3) fail(path, line, "fewer than 3 samples");
  return table;
}

}  // namespace

Trajectory load_trajectory_csv(const std::string& path) {
  const Table table = read_table(path, 0);
  Trajectory demo;
  const Eigen::Index n = static_cast<Eigen::Index>(table.t.size());
  const Eigen::Index dims = static_cast<Eigen::Index>(table.rows[0].size());
  demo.t.resize(n);
  demo.y.resize(n, dims);
  for (Eigen::Index j = 0; j < n; ++j) {
    demo.t[j] = table.t[j];
    for (Eigen::Index d = 0; d < dims; ++d) demo.y(j, d) = table.rows[j][d];
  }
  return demo;
}

OrientationTrajectory load_orientation_csv(const std::string& path) {
  const Table table = read_table(path, 5);
  OrientationTrajectory demo;
  const Eigen::Index n = static_cast<Eigen::Index>(table.t.size());
  demo.t.resize(n);
  demo.q.resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    demo.t[j] = table.t[j];
    const std::vector<double>& r = table.rows[j];
    Eigen::Quaterniond q(r[0], r[1], r[2], r[3]);
    const double norm = q.coeffs().norm();
    if (std::fabs(norm - 1.0) > 1e-3) {
      std::ostringstream what;
      what << "sample " << j << ": |q| = " << norm << ", expected a unit quaternion (within 1e-3)";
      fail(path, 0, what.str());
    }
    demo.q[j] = q.normalized();
  }
  return demo;
}

}  // namespace dmpfield
