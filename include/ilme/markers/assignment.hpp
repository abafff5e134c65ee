// Minimum-cost assignment (the Hungarian method with potentials, O(rows^2 * cols)).
//
// Tracking uses it to choose the best assignment of all markers to candidates at once, instead of
// the thesis's marker-by-marker greedy loop; identification uses it to match a fitted layout to
// the candidate points. Sizes are small (12 markers x ~20 candidates), so a dense matrix is fine.
#pragma once

#include <cstddef>
#include <vector>

namespace ilme::markers {

// `cost` is row-major rows x cols with rows <= cols; every entry finite. Returns, per row, the
// column assigned to it, each column used at most once, minimising the total cost.
std::vector<std::size_t> minCostAssignment(const std::vector<double>& cost, std::size_t rows,
                                           std::size_t cols);

}  // namespace ilme::markers
