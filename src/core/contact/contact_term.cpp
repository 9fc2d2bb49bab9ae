#include "inflatable_deployment/core/contact/contact_term.hpp"

#include <omp.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

#include "inflatable_deployment/core/contact/proximity.hpp"
#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/parallel.hpp"

namespace inflatable_deployment {
namespace core {
namespace contact {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kMemoryFootprintTolerance = ContactModel::kMemoryFootprintTolerance;
constexpr double kFootprintTolerance = ContactModel::kFootprintTolerance;
/// Loops over fewer items than this run on one thread (a parallel region costs more than it
/// saves on small meshes, and much more on an oversubscribed machine).
constexpr int kParallelThreshold = 4096;

/// Grows `v` to at least `size` elements with headroom; counts the growth.
template <typename Vector>
void ensureSize(Vector& v, std::size_t size, long long& growths) {
  if (v.size() < size) {
    v.resize(size + size / 4 + 16);
    ++growths;
  }
}

/// Smallest barycentric weight of a node-triangle record (how far inside its footprint).
double insideness(const ContactRecord& r) {
  return std::min(-r.coefficient[1], std::min(-r.coefficient[2], -r.coefficient[3]));
}

/// True if `r` is the same contact as one of records[first, last): same side, and that
/// triangle holds every vertex of the feature (vertex, edge or the triangle itself) that r's
/// projection is near, i.e. the vertices with weight > kFootprintTolerance.
bool duplicateContact(const std::vector<ContactRecord>& records, std::size_t first, std::size_t last,
                      const ContactRecord& r) {
  int support[3];
  int num_support = 0;
  for (int m = 1; m < 4; ++m) {
    if (-r.coefficient[m] > kFootprintTolerance) support[num_support++] = r.nodes[m];
  }
  if (num_support == 3) return false;  // well inside: a contact of its own
  for (std::size_t q = first; q < last; ++q) {
    const ContactRecord& kept = records[q];
    if (kept.normal.dot(r.normal) <= 0.0) continue;
    bool holds_all = true;
    for (int v = 0; v < num_support && holds_all; ++v) {
      holds_all = kept.nodes[1] == support[v] || kept.nodes[2] == support[v] || kept.nodes[3] == support[v];
    }
    if (holds_all) return true;
  }
  return false;
}

}  // namespace

ContactTerm::ContactTerm(const Model& model) : ContactTerm(model, ContactModel::resolve(model.scenario.contact, model.assembly)) {}

ContactTerm::ContactTerm(const Model& model, const ContactModel& parameters)
    : parameters_(parameters),
      triangles_(model.assembly.triangles),
      num_nodes_(model.numNodes()),
      neighbours_(model.assembly.triangles, model.numNodes()),
      list_(model.assembly.triangles, neighbours_, model.numNodes(), parameters.memory_band_m, kMemoryFootprintTolerance,
            parameters.cell_size_m > 0.0 ? parameters.cell_size_m : 1.0,
            0.5 * (parameters.cell_size_m > 0.0 ? parameters.cell_size_m : 1.0)),
      edge_hash_(parameters.cell_size_m > 0.0 ? parameters.cell_size_m : 1.0, 0) {
  // Start-up check: the folded configuration must be free of contact within h*.
  if (parameters_.enabled) checkConfigurationFreeOfContact(parameters_, model.assembly);

  list_.setExclusions(contactExclusions(model.assembly, neighbours_));
  list_.setMemoryBudget(parameters_.memory_budget_bytes);
  edge_hash_.setMemoryBudget(parameters_.memory_budget_bytes);
  node_mass_ = model.node_mass.size() == num_nodes_ ? model.node_mass : Eigen::VectorXd::Zero(num_nodes_);
  node_stiffness_ = Eigen::VectorXd::Constant(num_nodes_, parameters_.stiffness_n_m);
  const double p_ref = referenceGaugePressure(model.scenario);
  if (parameters_.stiffness_derived && parameters_.enabled && p_ref > 0.0 && model.node_mass.size() == num_nodes_) {
    // Pressure-scaled penalty (see contact_model.hpp), the part without dt: 2 p_ref A / h*, A
    // the node's tributary area (a third of each unstressed triangle); the m / dt^2 cap is applied
    // with the step in use at the first compute() (applyTimeStep()).
    node_pressure_stiffness_ = Eigen::VectorXd::Zero(num_nodes_);
    const Positions& x0 = model.assembly.unstressed;
    for (int t = 0; t < triangles_.cols(); ++t) {
      const double third = (x0.col(triangles_(1, t)) - x0.col(triangles_(0, t))).cross(x0.col(triangles_(2, t)) - x0.col(triangles_(0, t))).norm() / 6.0;
      for (int v = 0; v < 3; ++v) node_pressure_stiffness_[triangles_(v, t)] += third * 2.0 * p_ref / parameters_.thickness_m;
    }
  }
  const int num_triangles = static_cast<int>(triangles_.cols());
  box_lower_.resize(3, num_triangles);
  box_upper_.resize(3, num_triangles);
  triangle_plane_.resize(4, num_triangles);
  if (parameters_.edge_edge) {
    edges_ = uniqueEdges(triangles_);
    edge_box_lower_.resize(3, edges_.cols());
    edge_box_upper_.resize(3, edges_.cols());
    edge_hash_ = SpatialHash(parameters_.cell_size_m > 0.0 ? parameters_.cell_size_m : 1.0, static_cast<int>(edges_.cols()));
    edge_hash_.setMemoryBudget(parameters_.memory_budget_bytes);
  }
  scratch_.resize(static_cast<std::size_t>(std::max(1, omp_get_max_threads())));
  edge_scratch_.resize(scratch_.size());
  memory_begin_.assign(static_cast<std::size_t>(num_nodes_) + 1, 0);
  if (parameters_.enabled && parameters_.collision_filter && num_triangles > 0) {
    // Fixed nodes and rigid-body nodes are immovable for the filter (infinite mass).
    Eigen::VectorXd inverse_mass = Eigen::VectorXd::Zero(num_nodes_);
    for (int n = 0; n < num_nodes_; ++n) {
      const bool fixed = model.node_fixed.size() == static_cast<std::size_t>(num_nodes_) && model.node_fixed[static_cast<std::size_t>(n)];
      const bool body = model.node_rigid_body.size() == static_cast<std::size_t>(num_nodes_) && model.node_rigid_body[static_cast<std::size_t>(n)] >= 0;
      if (!fixed && !body && node_mass_[n] > 0.0) inverse_mass[n] = 1.0 / node_mass_[n];
    }
    filter_ = std::make_unique<CollisionFilter>(triangles_, inverse_mass, parameters_.thickness_m,
                                                parameters_.cell_size_m > 0.0 ? parameters_.cell_size_m : 1.0,
                                                parameters_.impact_zones);
  }
}

bool ContactTerm::filterUpdate(StepContext& ctx, Positions& next) {
  if (!filter_) return false;
  const CollisionFilterReport report = filter_->apply(ctx.state.node_position, next, list_);
  ContactDiagnostics& d = ctx.state.contact;
  d.collisions = report.collisions;
  d.zone_nodes = report.zone_nodes;
  d.total_collisions += report.collisions;
  d.total_zone_nodes += report.zone_nodes;
  d.list_rebuilds = list_.rebuilds();  // the filter's own ensure() may have rebuilt them
  d.near_list_rebuilds = list_.nearRebuilds();
  if (!report.resolved) {
    throw NumericalError("contact: the collision filter could not keep node " + std::to_string(report.first_node) +
                         " from passing through a triangle (impact zones did not converge after " +
                         std::to_string(report.passes) + " passes)");
  }
  return report.collisions > 0 || report.zone_nodes > 0;
}

void ContactTerm::forget() {
  std::fill(memory_begin_.begin(), memory_begin_.end(), 0);
  have_previous_ = false;
  list_.invalidate();
}

long long ContactTerm::bufferGrowths() const {
  return growths_ + list_.bufferGrowths() + edge_hash_.numGrowths() + (filter_ ? filter_->bufferGrowths() : 0);
}

void ContactTerm::timeStepChanged(double dt_s, bool implicit) {
  implicit_ = implicit;
  step_s_ = dt_s;
  if (!(dt_s > 0.0)) return;
  if (!implicit) {
    node_stiffness_.setConstant(parameters_.stiffness_n_m);
    applyTimeStep(dt_s);
    return;
  }
  for (int n = 0; n < num_nodes_; ++n) {
    const double stable = ContactModel::kStableStiffnessFraction * node_mass_[n] / (dt_s * dt_s);
    const double wanted = node_pressure_stiffness_.size() == num_nodes_ ? std::max(parameters_.stiffness_n_m, node_pressure_stiffness_[n])
                                                                        : parameters_.stiffness_n_m;
    node_stiffness_[n] = node_mass_[n] > 0.0 ? std::min(wanted, stable) : wanted;
  }
}

void ContactTerm::applyTimeStep(double dt) {
  if (node_pressure_stiffness_.size() != num_nodes_ || !(dt > 0.0)) return;
  for (int n = 0; n < num_nodes_; ++n) {
    const double stable = ContactModel::kStableStiffnessFraction * node_mass_[n] / (dt * dt);
    node_stiffness_[n] = std::max(parameters_.stiffness_n_m, std::min(node_pressure_stiffness_[n], stable));
  }
}

double ContactTerm::compute(StepContext& ctx, Forces& force) {
  if (ctx.state.steps == 0) {  // a new run (or a reset): no memory of the last one
    forget();
    if (implicit_) {
      timeStepChanged(ctx.dt_s, true);
    } else {
      applyTimeStep(ctx.dt_s);
    }
  }
  return evaluate(ctx.state.node_position, force, ctx.state.contact);
}

void ContactTerm::updateBoxes(const Positions& x) {
  // The pass's pre-test computes n . x_a - n . x_i instead of n . (x_a - x_i). Both are within
  // 4 eps sum_k |n_k| (|x_ak| + |x_ik|) <= 8 eps max_n |x_n|_1 of the exact value (|n_k| <= 1), so
  // they differ by at most 16 eps max |x|_1: widened by that, the pre-test rejects only pairs the
  // exact test rejects, and the pass's results are those of the exact test alone.
  // One pass over the nodes for it and for the fastest node's last step, which sets the skin if
  // the list must be rebuilt.
  double largest = 0.0, step = 0.0;
  for (int n = 0; n < num_nodes_; ++n) {
    largest = std::max(largest, x.col(n).lpNorm<1>());
    if (have_previous_) step = std::max(step, (x.col(n) - previous_positions_.col(n)).squaredNorm());
  }
  step = std::sqrt(step);
  plane_test_margin_ = std::isfinite(largest) ? 16.0 * std::numeric_limits<double>::epsilon() * largest + 1e-300
                                              : std::numeric_limits<double>::infinity();
  list_.ensure(x, nullptr, step);
  // The boxes and planes of the near list's triangles, the only ones the pass reads.
  const std::vector<int>& near = list_.nearTriangles();
  const int num_near = static_cast<int>(near.size());
  const double band = parameters_.memory_band_m;
  parallelFor(num_near, num_near >= kParallelThreshold, [&](int q) {
    const int t = near[static_cast<std::size_t>(q)];
    const Vec3 a = x.col(triangles_(0, t)), b = x.col(triangles_(1, t)), c = x.col(triangles_(2, t));
    Vec3 lower, upper;
    footprintBox(a, b, c, band, kMemoryFootprintTolerance, lower, upper);
    box_lower_.col(t) = lower;
    box_upper_.col(t) = upper;
    // Unit normal for the quick plane-distance rejection (NaN for a degenerate triangle).
    const Vec3 area_normal = (b - a).cross(c - a);
    const Vec3 normal = area_normal / area_normal.norm();
    triangle_plane_.col(t) << normal, normal.dot(a);
  });
}

void ContactTerm::nodeTrianglePass(const Positions& x) {
  const double thickness = parameters_.thickness_m;
  const double band = parameters_.memory_band_m;
  const double band_pretest_shared = band + plane_test_margin_;
  for (ThreadScratch& s : scratch_) {
    s.records.clear();
    s.memory.clear();
    s.min_gap = kInfinity;
    s.candidates = 0;
    s.crossing_nodes = 0;
    s.fold_over_nodes = 0;
    s.first_crossing_node = -1;
  }
  // One contiguous node range per thread (static schedule), so the thread lists concatenated
  // in thread order are in node order.
  parallelRegion(num_nodes_ >= kParallelThreshold, [&] {
    ThreadScratch& s = scratch_[static_cast<std::size_t>(omp_get_thread_num())];
    // The pre-test's inputs in the body's own locals (not reloaded through the closure).
    const double band_pretest = band_pretest_shared;
    const double* const planes = triangle_plane_.data();
    const int* const entry_triangle = list_.nearTriangleData();
    const char* const entry_kind = list_.nearKindData();
#pragma omp for schedule(static)
    for (int a = 0; a < num_nodes_; ++a) {
      const Vec3 x_a = x.col(a);
      const double stiffness = node_stiffness_[a];
      bool crossed = false, folded_over = false;
      const std::size_t first_record = s.records.size();
      int memory_cursor = memory_begin_[static_cast<std::size_t>(a)];
      const int memory_end = memory_begin_[static_cast<std::size_t>(a) + 1];
      // The near list: the list's entries that can be in reach before its next rebuild, in
      // the list's order (proximity_list.hpp).
      const int list_end = list_.nearEnd(a);
      for (int e = list_.nearBegin(a); e < list_end; ++e) {
        // Pre-test (about 99 % of the listed pairs end here): the plane distance in offset form,
        // from one contiguous column, widened by its round-off bound (updateBoxes()).
        const double* plane = planes + 4 * static_cast<std::ptrdiff_t>(entry_triangle[e]);
        if (!(std::abs(plane[0] * x_a[0] + plane[1] * x_a[1] + plane[2] * x_a[2] - plane[3]) < band_pretest)) continue;
        [&] {
          const int t = entry_triangle[e];
          const int i = triangles_(0, t), j = triangles_(1, t), k = triangles_(2, t);
          // Quick rejections: beyond the band from the plane (or a degenerate triangle), or
          // outside the inflated box; then the full narrow phase.
          if (!(std::abs(triangle_plane_.col(t).head<3>().dot(x_a - x.col(i))) < band)) return;
          if (outsideBox(x_a, box_lower_.col(t), box_upper_.col(t))) return;
          NodeTriangleProximity p;
          if (!nodeTriangleProximity(x_a, x.col(i), x.col(j), x.col(k), p)) return;
          const double distance = std::abs(p.signed_distance);
          if (distance >= band || !p.insideFootprint(kMemoryFootprintTolerance)) return;
          // Side of the plane; exactly on it, the remembered side. Both the proximity list and the
          // memory list run in increasing triangle order: one forward cursor finds the entry.
          while (memory_cursor < memory_end && memory_triangle_[static_cast<std::size_t>(memory_cursor)] < t) ++memory_cursor;
          const int previous = memory_cursor < memory_end && memory_triangle_[static_cast<std::size_t>(memory_cursor)] == t
                                   ? memory_side_[static_cast<std::size_t>(memory_cursor)]
                                   : 0;
          const int remembered = previous > 0 ? 1 : (previous < 0 ? -1 : 0);
          const int geometric = p.signed_distance > 0.0 ? 1 : (p.signed_distance < 0.0 ? -1 : (remembered != 0 ? remembered : 1));
          // A change of side is a crossing only if the node passed through the triangle itself in
          // the last step (continuous test, no tolerance); sliding round an edge or a crease is not.
          // A crossed node stays held on its remembered side (code +-2) until it is back there.
          bool inverted = false;
          if (remembered != 0 && remembered != geometric) {
            if (previous == 2 * remembered) {
              inverted = true;
            } else if (have_previous_ &&
                       nodeCrossesTriangle(previous_positions_.col(a), previous_positions_.col(i), previous_positions_.col(j),
                                           previous_positions_.col(k), x_a, x.col(i), x.col(j), x.col(k), 0.0)) {
              inverted = true;
              if (entry_kind[e] != 0) {  // a fold-over or crease pair (ProximityList::penaltyOnly)
                folded_over = true;
              } else {
                crossed = true;
              }
            }
          }
          const int side = inverted ? remembered : geometric;
          s.memory.push_back({a, t, static_cast<signed char>(inverted ? 2 * side : side)});
          if (!p.insideFootprint(inverted ? kMemoryFootprintTolerance : kFootprintTolerance)) return;
          ++s.candidates;
          s.min_gap = std::min(s.min_gap, distance);
          // Penetration h* - side h: h* - |h| on the node's side, h* + |h| for a held crossed node
          // (continuous through h = 0, so the penalty stays conservative).
          const double penetration = thickness - static_cast<double>(side) * p.signed_distance;
          if (!(penetration > 0.0)) return;
          // Footprint ramp: outside the triangle (smallest weight w in [-tol, 0]) the potential
          // fades smoothly, 1/2 k pen^2 phi(w), so a node entering a footprint sideways within h*
          // does not meet a step of potential; phi's gradient is a lateral force off the edge.
          double phi = 1.0, lateral_scale = 0.0;
          Vec3 lateral = Vec3::Zero();
          if (!inverted) {
            const double w[3] = {p.weight_i, p.weight_j, p.weight_k};
            const int m = w[0] <= w[1] ? (w[0] <= w[2] ? 0 : 2) : (w[1] <= w[2] ? 1 : 2);
            if (w[m] < 0.0) {
              const double u = (w[m] + kFootprintTolerance) / kFootprintTolerance;  // in (0, 1)
              phi = u * u * (3.0 - 2.0 * u);
              lateral_scale = 6.0 * u * (1.0 - u) / kFootprintTolerance;  // dphi/dw
              // Gradient of w_m in A: from the opposite edge towards vertex m, magnitude 1 / height.
              const int corner[3] = {i, j, k};
              const Vec3 vm = x.col(corner[m]), e0 = x.col(corner[(m + 1) % 3]), e1 = x.col(corner[(m + 2) % 3]);
              const Vec3 edge = e1 - e0;
              const Vec3 foot = e0 + (vm - e0).dot(edge) / edge.squaredNorm() * edge;
              const Vec3 altitude = vm - foot;
              lateral = altitude / altitude.squaredNorm();
            }
          }
          // Penalty (Eqs 16-17): push A to its side; reaction by barycentric weights.
          ContactRecord r;
          r.nodes[0] = a;
          r.nodes[1] = i;
          r.nodes[2] = j;
          r.nodes[3] = k;
          r.coefficient[0] = 1.0;
          r.coefficient[1] = -p.weight_i;
          r.coefficient[2] = -p.weight_j;
          r.coefficient[3] = -p.weight_k;
          r.triangle = t;
          r.normal = static_cast<double>(side) * p.normal;
          r.distance_m = distance;
          r.penetration_m = penetration;
          r.footprint_weight = phi;
          // -grad of 1/2 k pen^2 phi on A: normal push k pen phi, lateral -1/2 k pen^2 phi' grad w
          // (pushes A off the edge); the triangle takes the reaction by the same weights.
          r.force = stiffness * penetration * phi * r.normal - 0.5 * stiffness * penetration * penetration * lateral_scale * lateral;
          r.stiffness_n_m = stiffness;
          r.mass_kg = node_mass_[a];
          s.records.push_back(r);
        }();
      }
      // A projection near a shared edge or vertex is seen by every triangle around it: keep the
      // one it is deepest inside (ties: lowest triangle index) of each such group. Insertion
      // sort of the node's few records, then compaction (shrinking never allocates).
      for (std::size_t r = first_record + 1; r < s.records.size(); ++r) {
        for (std::size_t q = r; q > first_record && insideness(s.records[q]) > insideness(s.records[q - 1]); --q) {
          std::swap(s.records[q], s.records[q - 1]);
        }
      }
      std::size_t kept = first_record;
      for (std::size_t r = first_record; r < s.records.size(); ++r) {
        if (!duplicateContact(s.records, first_record, kept, s.records[r])) s.records[kept++] = s.records[r];
      }
      s.records.resize(kept);
      if (folded_over) ++s.fold_over_nodes;
      if (crossed) {
        if (s.crossing_nodes == 0) s.first_crossing_node = a;
        ++s.crossing_nodes;
      }
    }
  });
}

void ContactTerm::edgeEdgePass(const Positions& x) {
  const int num_edges = static_cast<int>(edges_.cols());
  const double thickness = parameters_.thickness_m;
  const Vec3 inflate = Vec3::Constant(thickness);
  parallelFor(num_edges, num_edges >= kParallelThreshold, [&](int e) {
    const Vec3 a = x.col(edges_(0, e)), b = x.col(edges_(1, e));
    edge_box_lower_.col(e) = a.cwiseMin(b) - inflate;
    edge_box_upper_.col(e) = a.cwiseMax(b) + inflate;
  });
  edge_hash_.build(edge_box_lower_, edge_box_upper_, num_edges);
  for (ThreadScratch& s : edge_scratch_) s.records.clear();
  parallelRegion(num_edges >= kParallelThreshold, [&] {
    ThreadScratch& s = edge_scratch_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(static)
    for (int e = 0; e < num_edges; ++e) {
      const int p0 = edges_(0, e), p1 = edges_(1, e);
      const Vec3 x_p0 = x.col(p0), x_p1 = x.col(p1);
      const Vec3 lower = x_p0.cwiseMin(x_p1), upper = x_p0.cwiseMax(x_p1);
      Eigen::Vector3i lo, hi, cell, owner;
      if (!edge_hash_.cellRange(lower, upper, lo, hi)) continue;
      for (cell[2] = lo[2]; cell[2] <= hi[2]; ++cell[2])
        for (cell[1] = lo[1]; cell[1] <= hi[1]; ++cell[1])
          for (cell[0] = lo[0]; cell[0] <= hi[0]; ++cell[0])
            edge_hash_.forEachBoxInCell(cell, [&](int f) {
              if (f <= e) return;
              const int q0 = edges_(0, f), q1 = edges_(1, f);
              if (q0 == p0 || q0 == p1 || q1 == p0 || q1 == p1) return;
              // Each pair once: in the cell holding the lower corner of (box e) n (inflated box f).
              const Vec3 corner = lower.cwiseMax(edge_box_lower_.col(f));
              if (!(corner.array() <= upper.cwiseMin(edge_box_upper_.col(f)).array()).all()) return;
              if (!edge_hash_.cellIndex(corner, owner) || owner != cell) return;
              EdgeEdgeProximity p;
              if (!edgeEdgeProximity(x_p0, x_p1, x.col(q0), x.col(q1), p)) return;
              // Endpoint cases belong to the node-triangle test.
              if (!(p.s > 0.0 && p.s < 1.0 && p.t > 0.0 && p.t < 1.0)) return;
              if (!(p.distance < thickness) || !(p.distance > 0.0)) return;
              ContactRecord r;
              r.nodes[0] = p0;
              r.nodes[1] = p1;
              r.nodes[2] = q0;
              r.nodes[3] = q1;
              r.coefficient[0] = 1.0 - p.s;
              r.coefficient[1] = p.s;
              r.coefficient[2] = -(1.0 - p.t);
              r.coefficient[3] = -p.t;
              r.edge_pair[0] = e;
              r.edge_pair[1] = f;
              r.normal = p.separation / p.distance;
              r.distance_m = p.distance;
              r.penetration_m = thickness - p.distance;
              const double stiffness = std::min(std::min(node_stiffness_[p0], node_stiffness_[p1]),
                                                std::min(node_stiffness_[q0], node_stiffness_[q1]));
              r.stiffness_n_m = stiffness;
              r.force = stiffness * r.penetration_m * r.normal;
              r.mass_kg = (1.0 - p.s) * node_mass_[p0] + p.s * node_mass_[p1];
              s.records.push_back(r);
            });
    }
  });
}

void ContactTerm::rebuildMemory() {
  std::size_t total = 0;
  for (const ThreadScratch& s : scratch_) total += s.memory.size();
  ensureSize(memory_triangle_, total, growths_);
  ensureSize(memory_side_, total, growths_);
  std::fill(memory_begin_.begin(), memory_begin_.end(), 0);
  std::size_t slot = 0;
  for (const ThreadScratch& s : scratch_) {
    for (const Memory& m : s.memory) {
      ++memory_begin_[static_cast<std::size_t>(m.node) + 1];
      memory_triangle_[slot] = m.triangle;
      memory_side_[slot] = m.side;
      ++slot;
    }
  }
  for (std::size_t n = 0; n < static_cast<std::size_t>(num_nodes_); ++n) memory_begin_[n + 1] += memory_begin_[n];
}

double ContactTerm::evaluate(const Positions& x, Forces& force, ContactDiagnostics& diagnostics) {
  const ContactDiagnostics previous = diagnostics;
  diagnostics = ContactDiagnostics();
  diagnostics.total_crossings = previous.total_crossings;
  diagnostics.total_fold_overs = previous.total_fold_overs;
  diagnostics.total_collisions = previous.total_collisions;
  diagnostics.total_zone_nodes = previous.total_zone_nodes;
  diagnostics.thickness_m = parameters_.thickness_m;
  diagnostics.min_gap_m = kInfinity;
  active_.clear();
  if (!parameters_.enabled || num_nodes_ == 0) return 0.0;

  // A thread count above the one at construction: more scratch lists (a one-off growth).
  const std::size_t threads = static_cast<std::size_t>(std::max(1, omp_get_max_threads()));
  if (scratch_.size() < threads) {
    scratch_.resize(threads);
    edge_scratch_.resize(threads);
    ++growths_;
  }
  // Track growth of the per-thread lists to prove the step stops allocating.
  for (ThreadScratch& s : scratch_) {
    s.records_capacity = s.records.capacity();
    s.memory_capacity = s.memory.capacity();
  }

  updateBoxes(x);
  nodeTrianglePass(x);
  rebuildMemory();
  if (parameters_.edge_edge) edgeEdgePass(x);

  // Accumulate in fixed order (node-triangle in node order, then edge-edge in edge order).
  double energy = 0.0;
  const std::size_t active_capacity = active_.capacity();
  auto apply = [&](const ContactRecord& r) {
    for (int m = 0; m < 4; ++m) force.col(r.nodes[m]) += r.coefficient[m] * r.force;
    energy += 0.5 * r.stiffness_n_m * r.penetration_m * r.penetration_m * r.footprint_weight;
    // Penetration proper: inside the triangle (a node beside it, on the fading ramp, is not in it).
    if (r.footprint_weight >= 1.0) diagnostics.max_penetration_m = std::max(diagnostics.max_penetration_m, r.penetration_m);
    active_.push_back(r);
  };
  for (const ThreadScratch& s : scratch_) {
    for (const ContactRecord& r : s.records) apply(r);
    diagnostics.candidate_pairs += s.candidates;
    diagnostics.min_gap_m = std::min(diagnostics.min_gap_m, s.min_gap);
    diagnostics.crossings += s.crossing_nodes;
    diagnostics.fold_overs += s.fold_over_nodes;
    if (diagnostics.first_crossing_node < 0) diagnostics.first_crossing_node = s.first_crossing_node;
  }
  const std::size_t node_triangle_contacts = active_.size();
  for (const ThreadScratch& s : edge_scratch_) {
    for (const ContactRecord& r : s.records) apply(r);
  }
  for (const ThreadScratch& s : scratch_) {
    if (s.records.capacity() != s.records_capacity || s.memory.capacity() != s.memory_capacity) ++growths_;
  }
  if (active_.capacity() != active_capacity) ++growths_;

  previous_positions_ = x;  // same size every step: no allocation once warm
  have_previous_ = true;
  diagnostics.active_contacts = static_cast<int>(active_.size());
  diagnostics.edge_edge_contacts = static_cast<int>(active_.size() - node_triangle_contacts);
  diagnostics.total_crossings += diagnostics.crossings;
  diagnostics.total_fold_overs += diagnostics.fold_overs;
  diagnostics.energy_j = energy;
  diagnostics.list_rebuilds = list_.rebuilds();
  diagnostics.near_list_rebuilds = list_.nearRebuilds();
  return energy;
}

void ContactTerm::candidatePairs(std::vector<std::pair<int, int>>& pairs) const {
  pairs.clear();
  for (int node = 0; node < num_nodes_; ++node) {
    for (int m = memory_begin_[static_cast<std::size_t>(node)]; m < memory_begin_[static_cast<std::size_t>(node) + 1]; ++m) {
      pairs.emplace_back(node, memory_triangle_[static_cast<std::size_t>(m)]);
    }
  }
}

double ContactDampingTerm::compute(StepContext& ctx, Forces& force) {
  if (ctx.state.node_velocity.cols() == force.cols()) evaluate(ctx.state.node_velocity, force);
  return 0.0;
}

void ContactDampingTerm::evaluate(const Velocities& v, Forces& force) const {
  const double ratio = contact_.parameters().damping_ratio;
  if (!(ratio > 0.0)) return;
  for (const ContactRecord& r : contact_.activeContacts()) {
    Vec3 relative = Vec3::Zero();
    for (int m = 0; m < 4; ++m) relative += r.coefficient[m] * v.col(r.nodes[m]);
    const double damping = 2.0 * ratio * std::sqrt(r.stiffness_n_m * r.mass_kg) * r.footprint_weight;  // [N s/m]
    const Vec3 f = -damping * r.normal.dot(relative) * r.normal;
    for (int m = 0; m < 4; ++m) force.col(r.nodes[m]) += r.coefficient[m] * f;
  }
}

std::vector<std::unique_ptr<ForceTerm>> makeContactTerms(const Model& model) {
  std::vector<std::unique_ptr<ForceTerm>> terms;
  if (!model.scenario.contact.enabled) return terms;
  auto contact = std::make_unique<ContactTerm>(model);
  const ContactTerm& ref = *contact;
  terms.push_back(std::move(contact));
  if (ref.parameters().damping_ratio > 0.0) terms.push_back(std::make_unique<ContactDampingTerm>(ref));
  return terms;
}

}  // namespace contact
}  // namespace core
}  // namespace inflatable_deployment
