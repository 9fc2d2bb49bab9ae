#pragma once
/// @file lens_mesh.hpp
/// Private to the fold models: the lens's node numbering, shared by the two lens folds (lens_fold
/// in lens_fold.cpp, lens_pleat in lens_pleat.cpp), and lens_fold's canopy nesting step.

#include "inflatable_deployment/core/geometry/fold_models.hpp"

namespace inflatable_deployment {
namespace core {
namespace geometry {

/// Lens node numbering: reflector apex 0, reflector rings 1..nr (nr = shared rim) of n nodes, then
/// the canopy rings nr-1..1 and the canopy apex (MemberGeometry::rings lists them in this order).
struct LensIndex {
  int nr = 0;  ///< rings per surface (rim included)
  int n = 0;   ///< nodes per ring
  int reflector(int i, int j) const { return i == 0 ? 0 : 1 + (i - 1) * n + ((j % n) + n) % n; }
  int canopy(int i, int j) const {
    if (i == nr) return reflector(nr, j);
    const int base = 1 + nr * n;
    if (i == 0) return base + (nr - 1) * n;
    return base + (nr - 1 - i) * n + ((j % n) + n) % n;
  }
  int count() const { return 2 + (2 * nr - 1) * n; }
  int reflectorTriangles() const { return n * (2 * nr - 1); }  ///< the first triangles are the reflector's
};

/// Step (1) of lens_fold (lens_pleat translates the canopy down the axis instead): every canopy
/// node (but the shared rim) is placed `offset_m` under its mirror partner on the folded
/// reflector, along the reflector's mitred inward normal there (the area-weighted normal,
/// lengthened by 1 / min cos to its faces, at most 4 x), so the layer gap is offset_m over every
/// face.
void nestCanopy(const LensIndex& index, double offset_m, MemberGeometry& geometry);

}  // namespace geometry
}  // namespace core
}  // namespace inflatable_deployment
