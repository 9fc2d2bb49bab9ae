#include "inflatable_deployment/core/contact/spatial_hash.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

namespace {
// Cells per axis are capped so that a cell key always fits 64 bits (2^21 per axis).
constexpr double kMaxCellsPerAxis = 2097151.0;
}  // namespace

SpatialHash::SpatialHash(double cell_size_m, int expected_boxes)
    : cell_size_(cell_size_m), inverse_cell_size_(1.0 / cell_size_m) {
  if (!(cell_size_m > 0.0) || !std::isfinite(cell_size_m)) {
    throw ConfigError("contact.cell_size_m", toText(cell_size_m), "a finite cell size > 0");
  }
  // About two buckets per box, a power of two, at least 2^10.
  int bits = 10;
  while ((1LL << bits) < 2LL * std::max(expected_boxes, 1) && bits < 30) ++bits;
  shift_ = 64 - bits;
  const std::size_t num_buckets = static_cast<std::size_t>(1) << bits;
  bucket_start_.assign(num_buckets + 1, 0);
  bucket_fill_.assign(num_buckets, 0);
  const std::size_t initial = static_cast<std::size_t>(std::max(expected_boxes, 1)) * 4;
  entry_key_.resize(initial);
  entry_box_.resize(initial);
}

bool SpatialHash::cellRange(const Vec3& lower, const Vec3& upper, Eigen::Vector3i& lo, Eigen::Vector3i& hi) const {
  if (!lower.allFinite() || !upper.allFinite()) return false;
  for (int d = 0; d < 3; ++d) {
    lo[d] = static_cast<int>(std::floor((lower[d] - origin_[d]) * inverse_cell_size_));
    hi[d] = static_cast<int>(std::floor((upper[d] - origin_[d]) * inverse_cell_size_));
    lo[d] = std::max(0, std::min(lo[d], extent_[d] - 1));
    hi[d] = std::max(0, std::min(hi[d], extent_[d] - 1));
  }
  // A box over millions of cells means the mesh has exploded (a triangle stretched over the
  // whole domain): refuse instead of looping for hours; the Simulator pauses on this error.
  const double cells = (hi[0] - lo[0] + 1.0) * (hi[1] - lo[1] + 1.0) * (hi[2] - lo[2] + 1.0);
  if (cells > 4.0e6) {
    throw NumericalError("contact: a bounding box spans " + toText(cells) + " hash cells of " + toText(cell_size_) +
                         " m (a triangle stretched over the domain: the mesh has blown up)");
  }
  return true;
}

bool SpatialHash::cellIndex(const Vec3& p, Eigen::Vector3i& cell) const {
  for (int d = 0; d < 3; ++d) {
    const double c = std::floor((p[d] - origin_[d]) * inverse_cell_size_);
    // Also rejects NaN (every comparison false).
    if (!(c >= 0.0 && c < static_cast<double>(extent_[d]))) return false;
    cell[d] = static_cast<int>(c);
  }
  return true;
}

bool SpatialHash::cellKey(const Vec3& p, std::uint64_t& key) const {
  Eigen::Vector3i cell;
  if (!cellIndex(p, cell)) return false;
  key = keyOf(cell[0], cell[1], cell[2]);
  return true;
}

void SpatialHash::build(const Eigen::Matrix3Xd& box_lower, const Eigen::Matrix3Xd& box_upper, int num_boxes) {
  // Grid origin and extent from the finite boxes.
  Vec3 lower = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 upper = -lower;
  for (int b = 0; b < num_boxes; ++b) {
    if (!box_lower.col(b).allFinite() || !box_upper.col(b).allFinite()) continue;
    lower = lower.cwiseMin(box_lower.col(b));
    upper = upper.cwiseMax(box_upper.col(b));
  }
  if (!(lower[0] <= upper[0])) {
    // No finite box: an empty grid (every query returns nothing).
    extent_.setZero();
    std::fill(bucket_start_.begin(), bucket_start_.end(), 0);
    num_entries_ = 0;
    return;
  }
  origin_ = lower;
  for (int d = 0; d < 3; ++d) {
    const double cells = std::floor((upper[d] - lower[d]) * inverse_cell_size_) + 1.0;
    extent_[d] = static_cast<int>(std::min(cells, kMaxCellsPerAxis));
  }

  // Budget: the entries the boxes would take, from their cell ranges alone (O(boxes)), before
  // any pass over their cells (a blown-up mesh would otherwise loop and allocate for minutes).
  {
    double wanted = 0.0;
    Eigen::Vector3i lo, hi;
    for (int b = 0; b < num_boxes; ++b) {
      if (!cellRange(box_lower.col(b), box_upper.col(b), lo, hi)) continue;
      wanted += (hi[0] - lo[0] + 1.0) * (hi[1] - lo[1] + 1.0) * (hi[2] - lo[2] + 1.0);
    }
    if (wanted * kBytesPerEntry > memory_budget_bytes_) {
      throw NumericalError("contact: the spatial hash would take " + toText(wanted) + " box-cell entries (" +
                           toText(wanted * kBytesPerEntry / 1e6) + " MB), above contact.memory_budget_mb = " +
                           toText(memory_budget_bytes_ / 1e6) + " MB (the mesh has blown up, or the budget is too small for it)");
    }
  }
  // Counting pass: entries per bucket.
  const std::size_t num_buckets = bucket_fill_.size();
  std::fill(bucket_start_.begin(), bucket_start_.end(), 0);
  long long total = 0;
  Eigen::Vector3i lo, hi;
  for (int b = 0; b < num_boxes; ++b) {
    if (!cellRange(box_lower.col(b), box_upper.col(b), lo, hi)) continue;
    for (int iz = lo[2]; iz <= hi[2]; ++iz)
      for (int iy = lo[1]; iy <= hi[1]; ++iy)
        for (int ix = lo[0]; ix <= hi[0]; ++ix) ++bucket_start_[bucketOf(keyOf(ix, iy, iz)) + 1];
    total += static_cast<long long>(hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1);
  }
  if (total > std::numeric_limits<int>::max()) {
    throw NumericalError("contact spatial hash: " + toText(total) +
                         " box-cell entries overflow the table (cell too small for the mesh)");
  }
  // Grow (rarely) with headroom, so later builds do not allocate.
  if (static_cast<std::size_t>(total) > entry_box_.size()) {
    const std::size_t capacity = static_cast<std::size_t>(total) + static_cast<std::size_t>(total) / 4;
    entry_key_.resize(capacity);
    entry_box_.resize(capacity);
    ++num_growths_;
  }
  // Prefix sum: bucket_start_[k] = first entry of bucket k.
  for (std::size_t k = 0; k < num_buckets; ++k) bucket_start_[k + 1] += bucket_start_[k];
  std::copy(bucket_start_.begin(), bucket_start_.end() - 1, bucket_fill_.begin());

  // Fill pass, boxes in increasing order (deterministic order within each cell).
  for (int b = 0; b < num_boxes; ++b) {
    if (!cellRange(box_lower.col(b), box_upper.col(b), lo, hi)) continue;
    for (int iz = lo[2]; iz <= hi[2]; ++iz)
      for (int iy = lo[1]; iy <= hi[1]; ++iy)
        for (int ix = lo[0]; ix <= hi[0]; ++ix) {
          const std::uint64_t key = keyOf(ix, iy, iz);
          const std::size_t slot = static_cast<std::size_t>(bucket_fill_[bucketOf(key)]++);
          entry_key_[slot] = key;
          entry_box_[slot] = b;
        }
  }
  num_entries_ = total;
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
