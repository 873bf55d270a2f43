#pragma once

// VisitGrid: where the robot has been and what its laser has seen, in the odometry frame (the
// corrected one). Part of core::State, so the controller keeps it for its whole run: it outlives
// every hierarchy, and a search that a new Find/Get hierarchy starts knows the ground the earlier
// ones covered (docs/RUNTIME.md, "Memory across hierarchies"). The controller marks visits from
// each odometry message and sightings from each laser scan; behaviors read it. Fixed size, no
// allocation; Mark() is a few array accesses, SeeRay() one per cell the ray crosses.

#include <array>
#include <cmath>
#include <cstdint>

namespace dbhg::core {

/// The nearest frontier (a free cell beside one never seen) and the way to it, as the controller
/// last found it (perception::FindFrontier): `waypoint` is the cell 2 m along the breadth-first
/// path from the robot's cell, or the frontier itself when nearer.
struct Frontier {
  bool valid = false;
  double x_m = 0.0;  ///< the frontier cell's centre, odometry frame
  double y_m = 0.0;
  double waypoint_x_m = 0.0;
  double waypoint_y_m = 0.0;
  std::int64_t stamp_us = -1;  ///< when it was found
};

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
      driven_[Index(ix, iy)] = 1;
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

  /// A range beam from (x0, y0) to (x1, y1) (odometry frame): the cells it crosses count one
  /// pass (seen free), the cell at its end one hit when `hit` (a return), else one pass; `exact`:
  /// the return lies where the beam ends (a laser beam; a sonar's lies anywhere across its cone).
  /// Cells outside the grid and a grid not anchored yet (no Mark()) are left alone.
  void SeeRay(double x0, double y0, double x1, double y1, bool hit, bool exact = false) noexcept {
    if (!anchored_) return;
    const double dx = x1 - x0;
    const double dy = y1 - y0;
    const double len = std::sqrt(dx * dx + dy * dy);
    // Half-cell steps: a cell the ray crosses is sampled at least once, except a corner clipped
    // by under half a cell's diagonal, which does not matter at this resolution.
    const int steps = static_cast<int>(len / (0.5 * kCellM)) + 1;
    int last = -1;
    int end = -1;
    int ix = 0;
    int iy = 0;
    if (CellOf(x1, y1, &ix, &iy)) end = static_cast<int>(Index(ix, iy));
    for (int k = 0; k < steps; ++k) {
      const double f = static_cast<double>(k) / steps;
      if (!CellOf(x0 + f * dx, y0 + f * dy, &ix, &iy)) continue;
      const int i = static_cast<int>(Index(ix, iy));
      if (i == last || i == end) continue;
      last = i;
      Bump(&passes_[static_cast<std::size_t>(i)]);
    }
    if (end >= 0)
      Bump(hit ? &hits_[static_cast<std::size_t>(end)] : &passes_[static_cast<std::size_t>(end)]);
    if (end >= 0 && hit && exact) Bump(&exact_hits_[static_cast<std::size_t>(end)]);
  }

  /// Cell (ix, iy) has been seen (a beam passed or ended in it) or visited.
  bool Seen(int ix, int iy) const noexcept {
    const std::size_t i = Index(ix, iy);
    return passes_[i] > 0 || hits_[i] > 0 || cells_[i] > 0;
  }
  /// Cell (ix, iy) holds something the laser returns from: hits at least a quarter of the
  /// beams through it (a wall's cell is crossed by beams grazing it, too), and the robot's
  /// centre has never been in it.
  bool Occupied(int ix, int iy) const noexcept {
    const std::size_t i = Index(ix, iy);
    return hits_[i] > 0 && 4 * hits_[i] >= passes_[i] && driven_[i] == 0;
  }
  /// Occupied by exact returns alone (the laser's): a wall where it is, not a sonar cone's guess.
  bool Walled(int ix, int iy) const noexcept {
    const std::size_t i = Index(ix, iy);
    return exact_hits_[i] > 0 && 4 * exact_hits_[i] >= passes_[i] && driven_[i] == 0;
  }
  /// Seen or visited, and not occupied: ground the robot can plan over.
  bool Free(int ix, int iy) const noexcept { return Seen(ix, iy) && !Occupied(ix, iy); }
  /// Any laser sighting at all (SeeRay() called with the grid anchored).
  bool HasSightings() const noexcept { return sightings_; }

  /// The controller's last frontier search over this grid.
  const Frontier& frontier() const noexcept { return frontier_; }
  void SetFrontier(const Frontier& f) noexcept { frontier_ = f; }

  /// Centre of cell (ix, iy), odometry frame (the grid anchored).
  double CellCentreX(int ix) const noexcept { return origin_x_m_ + (ix + 0.5) * kCellM; }
  double CellCentreY(int iy) const noexcept { return origin_y_m_ + (iy + 0.5) * kCellM; }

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

  static std::size_t Index(int ix, int iy) noexcept {
    return static_cast<std::size_t>(iy) * static_cast<std::size_t>(kCells) +
           static_cast<std::size_t>(ix);
  }

 private:
  void Bump(std::uint8_t* c) noexcept {
    sightings_ = true;
    if (*c < kOutside) ++*c;
  }

  std::array<std::uint8_t, kCells * kCells> cells_{};       // visits
  std::array<std::uint8_t, kCells * kCells> driven_{};      // 1: the robot's centre has been in it
  std::array<std::uint8_t, kCells * kCells> passes_{};      // beams through the cell (saturating)
  std::array<std::uint8_t, kCells * kCells> hits_{};        // beams ending in a return in it
  std::array<std::uint8_t, kCells * kCells> exact_hits_{};  // of which exact (laser) returns
  bool sightings_ = false;
  Frontier frontier_;
  bool anchored_ = false;
  double origin_x_m_ = 0.0;  ///< world position of cell (0, 0)'s corner
  double origin_y_m_ = 0.0;
  int cell_ix_ = -1;  ///< the cell of the last Mark()
  int cell_iy_ = -1;
  std::int64_t cell_since_us_ = 0;
};

}  // namespace dbhg::core
