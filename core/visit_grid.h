#pragma once

// VisitGrid: where the robot has been, in the odometry frame. Part of core::State, so the
// controller keeps it for its whole run: it outlives every hierarchy, and a search that a new
// Find/Get hierarchy starts knows the ground the earlier ones covered (docs/RUNTIME.md, "Memory
// across hierarchies"). The controller marks it from each odometry message; behaviors read it.
// Fixed size, no allocation; Mark() is a few array accesses.

#include <array>
#include <cstdint>

namespace dbhg::core {

class VisitGrid {
 public:
  static constexpr int kCells = 60;                    ///< grid side (cells)
  static constexpr double kCellM = 0.5;                ///< cell side; the grid spans 30 m
  static constexpr std::int64_t kDwellUs = 3'000'000;  ///< time in one cell that counts again
  static constexpr int kOutside = 255;                 ///< Visits() outside the grid

  /// The robot is at `pose` at `now_us`. The first call centres the grid on the pose. Entering
  /// a cell counts one visit, and every kDwellUs spent in it one more; the 8 cells around it
  /// count as seen (1 visit) if not visited yet: the robot is about a cell wide and its sensors
  /// reach further, so a lane beside a driven one is not new ground.
  void Mark(double x_m, double y_m, std::int64_t now_us) noexcept {
    if (!anchored_) {
      origin_x_m_ = x_m - 0.5 * kCells * kCellM;
      origin_y_m_ = y_m - 0.5 * kCells * kCellM;
      anchored_ = true;
    }
    int ix = 0;
    int iy = 0;
    if (!CellOf(x_m, y_m, &ix, &iy)) return;
    std::uint8_t& v = cells_[Index(ix, iy)];
    if (ix != cell_ix_ || iy != cell_iy_) {
      cell_ix_ = ix;
      cell_iy_ = iy;
      cell_since_us_ = now_us;
      if (v < kOutside) ++v;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int jx = ix + dx;
          const int jy = iy + dy;
          if ((dx == 0 && dy == 0) || jx < 0 || jy < 0 || jx >= kCells || jy >= kCells) continue;
          std::uint8_t& u = cells_[Index(jx, jy)];
          if (u == 0) u = 1;
        }
      }
    } else if (now_us - cell_since_us_ >= kDwellUs) {
      cell_since_us_ = now_us;
      if (v < kOutside) ++v;
    }
  }

  /// Forgets everything (the next Mark() anchors the grid again).
  void Clear() noexcept { *this = VisitGrid{}; }

  bool anchored() const noexcept { return anchored_; }

  /// The cell holding the world point (odometry frame); false outside the grid or before the
  /// first Mark().
  bool CellOf(double x_m, double y_m, int* ix, int* iy) const noexcept {
    if (!anchored_) return false;
    const double fx = (x_m - origin_x_m_) / kCellM;
    const double fy = (y_m - origin_y_m_) / kCellM;
    if (!(fx >= 0.0 && fy >= 0.0 && fx < kCells && fy < kCells)) return false;
    *ix = static_cast<int>(fx);
    *iy = static_cast<int>(fy);
    return true;
  }

  /// Visits of the cell holding the world point; kOutside outside the grid or before the first
  /// Mark().
  int Visits(double x_m, double y_m) const noexcept {
    int ix = 0;
    int iy = 0;
    if (!CellOf(x_m, y_m, &ix, &iy)) return kOutside;
    return cells_[Index(ix, iy)];
  }

  /// Visits of cell (ix, iy), both in [0, kCells).
  int CellVisits(int ix, int iy) const noexcept { return cells_[Index(ix, iy)]; }

  /// Cells visited (count > 0).
  int VisitedCells() const noexcept {
    int n = 0;
    for (const std::uint8_t c : cells_) n += c > 0 ? 1 : 0;
    return n;
  }

  static std::size_t Index(int ix, int iy) noexcept { return static_cast<std::size_t>(iy * kCells + ix); }

 private:
  std::array<std::uint8_t, kCells * kCells> cells_{};
  bool anchored_ = false;
  double origin_x_m_ = 0.0;  ///< world position of cell (0, 0)'s corner
  double origin_y_m_ = 0.0;
  int cell_ix_ = -1;  ///< the cell of the last Mark()
  int cell_iy_ = -1;
  std::int64_t cell_since_us_ = 0;
};

}  // namespace dbhg::core
