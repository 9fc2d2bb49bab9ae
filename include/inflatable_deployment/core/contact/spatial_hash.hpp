#pragma once
/// @file spatial_hash.hpp
/// Broad phase of self-contact: a uniform grid of cubic cells stored as a fixed-size hash table
/// filled by counting sort. Boxes (inflated triangle or edge bounding boxes) are inserted into
/// every cell they overlap; a point query returns the boxes of the one cell that contains it.
/// A box inflated by a band d therefore reaches every point within d of its primitive.
///
/// Allocation: the bucket table is sized once (about 2 buckets per box, a power of two); the
/// entry array grows only when a build needs more entries than every earlier build (with 25 %
/// headroom), so after the first steps build() allocates nothing. Different cells that share a
/// bucket are told apart by their exact cell key. Results are deterministic: within a cell the
/// boxes come in increasing index order.

#include <cstdint>
#include <vector>

#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

class SpatialHash {
 public:
  /// @param cell_size_m   edge of a cubic cell [m], > 0
  /// @param expected_boxes number of boxes per build (sizes the bucket table)
  SpatialHash(double cell_size_m, int expected_boxes);

  /// Rebuilds from `num_boxes` boxes, columns 0 .. num_boxes-1 of box_lower / box_upper
  /// (3 x >= num_boxes) [m]. Boxes with a non-finite corner are skipped.
  /// Throws NumericalError, before it allocates or fills anything, if the boxes overlap more
  /// box-cell entries than the memory budget holds (memoryBudget()).
  void build(const Eigen::Matrix3Xd& box_lower, const Eigen::Matrix3Xd& box_upper, int num_boxes);

  /// Memory the entry table may take [bytes] (kBytesPerEntry each); 512 MB until set.
  void setMemoryBudget(double bytes) { memory_budget_bytes_ = bytes; }
  double memoryBudget() const { return memory_budget_bytes_; }
  /// Bytes of one box-cell entry (key and box).
  static constexpr double kBytesPerEntry = sizeof(std::uint64_t) + sizeof(int);

  /// Entries of the bucket of the cell that contains p (an upper bound of the boxes
  /// forEachBoxAt(p) visits; 0 outside the grid).
  std::size_t bucketSizeAt(const Vec3& p) const {
    std::uint64_t key = 0;
    if (!cellKey(p, key)) return 0;
    const std::size_t bucket = bucketOf(key);
    return static_cast<std::size_t>(bucket_start_[bucket + 1] - bucket_start_[bucket]);
  }

  /// Calls visit(box) for each box inserted in the cell that contains p, each exactly once.
  template <typename Visitor>
  void forEachBoxAt(const Vec3& p, Visitor&& visit) const {
    std::uint64_t key = 0;
    if (!cellKey(p, key)) return;
    const std::size_t bucket = bucketOf(key);
    for (int e = bucket_start_[bucket]; e < bucket_start_[bucket + 1]; ++e) {
      if (entry_key_[static_cast<std::size_t>(e)] == key) visit(entry_box_[static_cast<std::size_t>(e)]);
    }
  }

  /// Calls visit(box) for each box inserted in grid cell `cell`, each exactly once.
  template <typename Visitor>
  void forEachBoxInCell(const Eigen::Vector3i& cell, Visitor&& visit) const {
    const std::uint64_t key = keyOf(cell[0], cell[1], cell[2]);
    const std::size_t bucket = bucketOf(key);
    for (int e = bucket_start_[bucket]; e < bucket_start_[bucket + 1]; ++e) {
      if (entry_key_[static_cast<std::size_t>(e)] == key) visit(entry_box_[static_cast<std::size_t>(e)]);
    }
  }

  /// Grid cell containing p; false if p is outside the grid of the last build (or not finite).
  bool cellIndex(const Vec3& p, Eigen::Vector3i& cell) const;
  /// Range of grid cells [lo, hi] (inclusive, clamped to the grid) a box overlaps; false if the
  /// box is not finite.
  bool cellRange(const Vec3& lower, const Vec3& upper, Eigen::Vector3i& lo, Eigen::Vector3i& hi) const;

  double cellSize() const { return cell_size_; }
  /// Box-cell entries of the last build.
  long long numEntries() const { return num_entries_; }
  /// How many times a build had to grow the entry array (stays constant once warmed up).
  long long numGrowths() const { return num_growths_; }

 private:
  bool cellKey(const Vec3& p, std::uint64_t& key) const;
  double memory_budget_bytes_ = 512.0e6;
  std::uint64_t keyOf(int ix, int iy, int iz) const {
    return static_cast<std::uint64_t>(ix) +
           static_cast<std::uint64_t>(extent_[0]) *
               (static_cast<std::uint64_t>(iy) + static_cast<std::uint64_t>(extent_[1]) * static_cast<std::uint64_t>(iz));
  }
  std::size_t bucketOf(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> shift_);
  }

  double cell_size_;                      ///< [m]
  double inverse_cell_size_;              ///< [1/m]
  Vec3 origin_ = Vec3::Zero();            ///< lower corner of cell (0, 0, 0) [m]
  Eigen::Vector3i extent_ = Eigen::Vector3i::Zero();  ///< cells per axis of the last build
  int shift_ = 63;                        ///< 64 - log2(num_buckets)
  std::vector<int> bucket_start_;         ///< (num_buckets + 1) first entry of each bucket
  std::vector<int> bucket_fill_;          ///< (num_buckets) scratch cursor of the counting sort
  std::vector<std::uint64_t> entry_key_;  ///< (capacity) cell key of each entry
  std::vector<int> entry_box_;            ///< (capacity) box index of each entry
  long long num_entries_ = 0;
  long long num_growths_ = 0;
};

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
