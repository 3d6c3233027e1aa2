#pragma once
// Reading reference values stored in tests/data: whitespace- or comma-separated numbers, with
// '#' starting a comment line.

#include <Eigen/Core>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace ctrl_test {

/// Full path of a file in tests/data.
inline std::string data_path(const std::string& name) {
  return std::string(CTRL_TEST_DATA_DIR) + "/" + name;
}

/// The non-comment lines of a data file, each as its numbers; empty when the file is missing.
inline std::vector<std::vector<double>> read_rows(const std::string& name) {
  std::ifstream in(data_path(name));
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream row(line);
    std::vector<double> r;
    double v;
    while (row >> v)
      r.push_back(v);
    if (!r.empty()) rows.push_back(r);
  }
  return rows;
}

/// Every number of a data file, in reading order.
inline std::vector<double> read_numbers(const std::string& name) {
  std::vector<double> values;
  for (const auto& row : read_rows(name))
    values.insert(values.end(), row.begin(), row.end());
  return values;
}

/// The rows of a data file as a matrix (all rows the same length as the first).
inline Eigen::MatrixXd read_matrix(const std::string& name) {
  const auto rows = read_rows(name);
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()),
                    rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size() && static_cast<Eigen::Index>(j) < m.cols(); ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return m;
}

}  // namespace ctrl_test
