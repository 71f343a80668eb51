#pragma once
// A depth map over a .bnt grid (thesis §4.1.2): point → cell look-up, bilinear depth, and the
// thesis's hole filling restricted to the inside of a polygon.
//
// Frames: "scan" is the .bnt frame (mm, x right, y up, z towards the camera); "grid" is
// (col, row) with row 0 the top row (BntGrid's in-memory order), fractional inside a cell.
// The grid is close to an affine image of the scan x, y (a regular scanner raster), but the
// look-up does not assume it globally: a kd-tree over the valid cells' x, y finds the
// nearest measured cell, and only the offset from that cell uses the grid's affine step.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "persona/core/landmarks.h"
#include "persona/scan/bosphorus.h"

namespace persona {

struct HoleFillReport {
  int holesInRegion = 0;  // background cells inside the polygon before filling
  int filled = 0;         // of those, how many received a depth
  int left = 0;           // holesInRegion - filled: cut off from every measured cell
  int waves = 0;          // frontier waves (thesis iterations) that were needed
};

class DepthMap {
 public:
  // Throws InvalidArgument when the grid has fewer than 3 non-collinear valid cells.
  explicit DepthMap(BntGrid grid);
  ~DepthMap();
  DepthMap(DepthMap&&) noexcept;
  DepthMap& operator=(DepthMap&&) noexcept;

  // The grid, with filled cells holding their filled x, y, z.
  const BntGrid& grid() const { return grid_; }
  // True for cells that were background in the file and received a value from fillHoles().
  bool isFilled(std::size_t cell) const { return filled_[cell] != 0; }
  const std::vector<std::uint8_t>& filledMask() const { return filled_; }
  // Known = measured or filled.
  bool isKnown(std::size_t cell) const { return !grid_.isHole(cell); }

  // Size of one grid step in mm (mean of the column and row steps).
  double cellSize() const;
  // Scan-frame x, y offset of one column (first column) and one row (second column).
  Eigen::Matrix2d gridStep() const { return scanFromGrid_.leftCols<2>(); }
  // Fractional grid position (col, row) of a scan-frame x, y: nearest measured cell by
  // kd-tree, then the local affine step. Valid anywhere, also outside the grid.
  Point2 gridFromScan(const Point2& xy) const;
  // Scan-frame x, y of a fractional grid position by the fitted affine raster.
  Point2 scanFromGrid(const Point2& colRow) const;
  // Distance in mm from x, y to the nearest measured cell.
  double distanceToMeasured(const Point2& xy) const;

  // Bilinear depth on the (filled) grid at scan-frame x, y. Corners that are still holes are
  // left out and the weights renormalised; nullopt when x, y is outside the grid or all four
  // corners are holes.
  std::optional<double> depthAt(const Point2& xy) const;
  // z of the measured cell nearest to x, y (kd-tree), however far: a fallback for points
  // off the grid, which callers must flag.
  double nearestMeasuredDepth(const Point2& xy) const;
  // Depth of the nearest known cell (measured or filled) within maxDistance mm.
  std::optional<double> nearestDepth(const Point2& xy, double maxDistance) const;

  // Thesis hole filling: every background cell inside the convex hull of 'polygon' (scan
  // frame x, y) gets the mean z of its known 8-neighbours, repeated until none is left. Done
  // as frontier waves: wave k fills, from the values known before it, every hole that touches
  // a known cell; the next wave is the unfilled holes around those just filled. Each hole is
  // visited once per wave it is in, never the whole grid per iteration. x, y of a filled
  // cell are its neighbours' x, y moved by the affine grid step, so the raster stays regular.
  HoleFillReport fillHoles(const Points2& polygon);
  // The cells inside the convex hull of 'polygon' (1 inside), rows x cols, row-major.
  std::vector<std::uint8_t> hullMask(const Points2& polygon) const;

 private:
  struct Index;
  BntGrid grid_;
  std::vector<std::uint8_t> filled_;
  // scan = a_ * (col, row, 1): least-squares affine raster over the measured cells.
  Eigen::Matrix<double, 2, 3> scanFromGrid_;
  Eigen::Matrix2d gridStepInverse_;
  std::unique_ptr<Index> index_;
};

}  // namespace persona
