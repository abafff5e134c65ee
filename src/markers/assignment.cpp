#include "ilme/markers/assignment.hpp"

#include <limits>
#include <stdexcept>

namespace ilme::markers {

std::vector<std::size_t> minCostAssignment(const std::vector<double>& cost, std::size_t rows,
                                           std::size_t cols) {
  if (rows > cols) throw std::logic_error("minCostAssignment: more rows than columns");
  if (cost.size() != rows * cols) throw std::logic_error("minCostAssignment: cost size");
  if (rows == 0) return {};
  // Shortest augmenting paths with row/column potentials; index 0 is a virtual start column.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(rows + 1, 0.0), v(cols + 1, 0.0);
  std::vector<std::size_t> row_of_col(cols + 1, 0), way(cols + 1, 0);
  std::vector<double> min_to(cols + 1);
  std::vector<char> used(cols + 1);
  for (std::size_t r = 1; r <= rows; ++r) {
    row_of_col[0] = r;
    std::size_t col0 = 0;
    std::fill(min_to.begin(), min_to.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[col0] = 1;
      const std::size_t r0 = row_of_col[col0];
      double delta = kInf;
      std::size_t col1 = 0;
      for (std::size_t c = 1; c <= cols; ++c) {
        if (used[c]) continue;
        const double reduced = cost[(r0 - 1) * cols + (c - 1)] - u[r0] - v[c];
        if (reduced < min_to[c]) {
          min_to[c] = reduced;
          way[c] = col0;
        }
        if (min_to[c] < delta) {
          delta = min_to[c];
          col1 = c;
        }
      }
      for (std::size_t c = 0; c <= cols; ++c) {
        if (used[c]) {
          u[row_of_col[c]] += delta;
          v[c] -= delta;
        } else {
          min_to[c] -= delta;
        }
      }
      col0 = col1;
    } while (row_of_col[col0] != 0);
    do {
      const std::size_t col1 = way[col0];
      row_of_col[col0] = row_of_col[col1];
      col0 = col1;
    } while (col0 != 0);
  }
  std::vector<std::size_t> col_of_row(rows, 0);
  for (std::size_t c = 1; c <= cols; ++c) {
    if (row_of_col[c] != 0) col_of_row[row_of_col[c] - 1] = c - 1;
  }
  return col_of_row;
}

}  // namespace ilme::markers
