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

/// Every number of a data file, in reading order; empty when the file is missing.
inline std::vector<double> read_numbers(const std::string& name) {
  std::ifstream in(data_path(name));
  std::vector<double> values;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    for (char& c : line)
      if (c == ',') c = ' ';
    std::istringstream row(line);
    double v;
    while (row >> v)
      values.push_back(v);
  }
  return values;
}

/// The rows of a data file as a matrix (every non-comment line one row, all the same length).
inline Eigen::MatrixXd read_matrix(const std::string& name) {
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
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()),
                    rows.empty() ? 0 : static_cast<Eigen::Index>(rows[0].size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < rows[i].size() && static_cast<Eigen::Index>(j) < m.cols(); ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  return m;
}

}  // namespace ctrl_test
