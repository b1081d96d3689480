#include "scenes/neighbours.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

namespace fibertwin {

std::vector<std::pair<int, int>> neighbour_pairs(const std::vector<Arm>& arms, const Model& model) {
  std::vector<double> reach(arms.size());
  double cell = 0;
  for (size_t i = 0; i < arms.size(); ++i)
    cell = std::max(
        cell, 2 * (reach[i] = arms[i].fixed() ? arms[i].fixed_radius : model.reach_mm(arms[i].l1)));
  if (arms.empty() || cell <= 0) return {};
  auto key = [&](long cx, long cy) {
    return (static_cast<long long>(cx) << 32) ^ (cy & 0xffffffffLL);
  };
  std::unordered_map<long long, std::vector<int>> grid;
  std::vector<long> cx(arms.size()), cy(arms.size());
  for (size_t i = 0; i < arms.size(); ++i) {
    cx[i] = static_cast<long>(std::floor(arms[i].base.x() / cell));
    cy[i] = static_cast<long>(std::floor(arms[i].base.y() / cell));
    grid[key(cx[i], cy[i])].push_back(static_cast<int>(i));
  }
  std::vector<std::pair<int, int>> pairs;
  for (size_t i = 0; i < arms.size(); ++i)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        auto it = grid.find(key(cx[i] + dx, cy[i] + dy));
        if (it == grid.end()) continue;
        for (int j : it->second)
          // Two fixed obstacles never move: nothing to plan or check between them.
          if (static_cast<size_t>(j) > i && !(arms[i].fixed() && arms[j].fixed()) &&
              (arms[i].base - arms[j].base).norm() < reach[i] + reach[j])
            pairs.emplace_back(static_cast<int>(i), j);
      }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace fibertwin
