#include "core/perception/frontier.h"

namespace dbhg::perception {

core::Frontier FindFrontier(const core::VisitGrid& grid, const core::Pose2& pose,
                            std::int64_t now_us, FrontierScratch* scratch, double min_m,
                            double waypoint_m) noexcept {
  core::Frontier result;
  result.stamp_us = now_us;
  if (!grid.HasSightings()) return result;
  int sx = 0;
  int sy = 0;
  if (!grid.CellOf(pose.x_m, pose.y_m, &sx, &sy)) return result;
  const int n = core::VisitGrid::kCells;
  const double cell = core::VisitGrid::kCellM;
  auto& parent = scratch->parent;
  auto& queue = scratch->queue;
  parent.fill(-1);
  const auto start = static_cast<std::int16_t>(core::VisitGrid::Index(sx, sy));
  parent[static_cast<std::size_t>(start)] = start;
  int head = 0;
  int tail = 0;
  queue[static_cast<std::size_t>(tail++)] = start;
  const double min_cells2 = (min_m / cell) * (min_m / cell);
  constexpr int kDx[4] = {1, -1, 0, 0};
  constexpr int kDy[4] = {0, 0, 1, -1};
  int found = -1;
  while (head < tail) {
    const int c = queue[static_cast<std::size_t>(head++)];
    const int cx = c % n;
    const int cy = c / n;
    const double ex = cx - sx;
    const double ey = cy - sy;
    if (ex * ex + ey * ey >= min_cells2) {
      bool frontier = false;
      for (int k = 0; k < 4 && !frontier; ++k) {
        const int jx = cx + kDx[k];
        const int jy = cy + kDy[k];
        frontier = jx >= 0 && jy >= 0 && jx < n && jy < n && !grid.Seen(jx, jy);
      }
      if (frontier) {
        found = c;
        break;
      }
    }
    for (int k = 0; k < 4; ++k) {
      const int jx = cx + kDx[k];
      const int jy = cy + kDy[k];
      if (jx < 0 || jy < 0 || jx >= n || jy >= n) continue;
      const std::size_t j = core::VisitGrid::Index(jx, jy);
      if (parent[j] >= 0 || !grid.Free(jx, jy)) continue;
      parent[j] = static_cast<std::int16_t>(c);
      queue[static_cast<std::size_t>(tail++)] = static_cast<std::int16_t>(j);
    }
  }
  if (found < 0) return result;
  int length = 0;
  for (int c = found; c != start; c = parent[static_cast<std::size_t>(c)]) ++length;
  const int steps = static_cast<int>(waypoint_m / cell);
  int waypoint = found;
  for (int k = 0; k < length - steps; ++k) waypoint = parent[static_cast<std::size_t>(waypoint)];
  result.valid = true;
  result.x_m = grid.CellCentreX(found % n);
  result.y_m = grid.CellCentreY(found / n);
  result.waypoint_x_m = grid.CellCentreX(waypoint % n);
  result.waypoint_y_m = grid.CellCentreY(waypoint / n);
  return result;
}

}  // namespace dbhg::perception
