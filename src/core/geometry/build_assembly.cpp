#include "inflatable_deployment/core/geometry/build_assembly.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/core/geometry/fold_primitives.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

using geometry::FoldOptions;
using geometry::MemberGeometry;
using geometry::Placement;

int materialIndex(const Assembly& assembly, const MemberParams& m) {
  for (size_t i = 0; i < assembly.materials.size(); ++i) {
    if (assembly.materials[i].name == m.material) return static_cast<int>(i);
  }
  if (m.material.empty() && assembly.materials.size() == 1) return 0;
  throw ConfigError(m.name + ".material", m.material, "a key of materials");
}

/// Appends one member's geometry to the global arrays; returns the member index.
int appendMember(Assembly& as, const MemberParams& m, const MemberGeometry& g) {
  const int node0 = as.numNodes();
  const int tri0 = as.numTriangles();
  const int comp0 = static_cast<int>(as.compartments.size());
  const int member = static_cast<int>(as.members.size());
  const int n = static_cast<int>(g.unstressed.cols());
  const int nt = static_cast<int>(g.triangles.cols());
  as.unstressed.conservativeResize(3, node0 + n);
  as.folded.conservativeResize(3, node0 + n);
  as.unstressed.rightCols(n) = g.unstressed;
  as.folded.rightCols(n) = g.folded;
  as.triangles.conservativeResize(3, tri0 + nt);
  as.triangles.rightCols(nt) = g.triangles.array() + node0;
  as.triangle_member.conservativeResize(tri0 + nt);
  as.triangle_compartment.conservativeResize(tri0 + nt);
  MemberMesh mm;
  mm.name = m.name;
  mm.type = m.type;
  mm.first_node = node0;
  mm.num_nodes = n;
  mm.first_triangle = tri0;
  mm.num_triangles = nt;
  mm.material = materialIndex(as, m);
  mm.section_radius_m = m.type == MemberType::Lens ? 0.0 : m.section_radius_m;
  for (const auto& ring : g.rings) {
    IndexList r;
    for (int id : ring) r.push_back(id + node0);
    mm.rings.push_back(r);
  }
  // Compartments, named per assembly.hpp.
  for (int c = 0; c < g.num_compartments; ++c) {
    Compartment comp;
    comp.name = m.type == MemberType::Lens ? m.name : m.name + "_" + std::to_string(c);
    comp.member = member;
    comp.design_volume_m3 = g.compartment_volume_m3[static_cast<size_t>(c)];
    comp.section_area_m2 = m.type == MemberType::Lens ? 0.0 : kPi * m.section_radius_m * m.section_radius_m;
    as.compartments.push_back(comp);
    mm.compartments.push_back(comp0 + c);
  }
  for (int t = 0; t < nt; ++t) {
    const int c = g.triangle_compartment[static_cast<size_t>(t)];
    as.triangle_member(tri0 + t) = member;
    as.triangle_compartment(tri0 + t) = comp0 + c;
    as.compartments[static_cast<size_t>(comp0 + c)].triangles.push_back(tri0 + t);
  }
  for (const auto& lc : g.caps) {
    Cap cap;
    cap.ring = mm.rings[static_cast<size_t>(lc.ring)];
    if (lc.reversed) std::reverse(cap.ring.begin(), cap.ring.end());
    cap.inside = lc.inside < 0 ? -1 : comp0 + lc.inside;
    cap.outside = lc.outside < 0 ? -1 : comp0 + lc.outside;
    const int cap_index = static_cast<int>(as.caps.size());
    as.caps.push_back(cap);
    if (cap.inside >= 0) as.compartments[static_cast<size_t>(cap.inside)].caps.emplace_back(cap_index, +1);
    if (cap.outside >= 0) as.compartments[static_cast<size_t>(cap.outside)].caps.emplace_back(cap_index, -1);
  }
  for (size_t h = 0; h < g.hinges.size(); ++h) {
    const auto& lh = g.hinges[h];
    Hinge hinge;
    const int index = m.type == MemberType::Torus ? lh.compartment_b : static_cast<int>(h);
    hinge.name = m.name + "_hinge_" + std::to_string(index);
    hinge.member = member;
    hinge.ring = mm.rings[static_cast<size_t>(lh.ring)];
    hinge.ring_a = mm.rings[static_cast<size_t>(lh.ring_a)];
    hinge.ring_b = mm.rings[static_cast<size_t>(lh.ring_b)];
    auto without_ring = [&](const IndexList& nodes) {
      IndexList out;
      for (int id : nodes) {
        const int gid = id + node0;
        if (std::find(hinge.ring.begin(), hinge.ring.end(), gid) == hinge.ring.end()) out.push_back(gid);
      }
      return out;
    };
    hinge.nodes_a = without_ring(g.segment_nodes[static_cast<size_t>(lh.compartment_a)]);
    hinge.nodes_b = without_ring(g.segment_nodes[static_cast<size_t>(lh.compartment_b)]);
    hinge.compartment_a = comp0 + lh.compartment_a;
    hinge.compartment_b = comp0 + lh.compartment_b;
    hinge.section_radius_m = m.section_radius_m;
    hinge.initial_included_angle_deg = lh.included_angle_deg;
    as.hinges.push_back(hinge);
  }
  as.members.push_back(mm);
  return member;
}

/// The node of `member` nearest to node `id` in the unstressed configuration, the partner of a
/// joint tie or a cable. Nodes equidistant to 1e-9 m (a symmetric layout: the tube ring and the
/// torus section are symmetric about the tube's radial plane) are told apart by the stowed
/// distance, the nearer taken, so that symmetric joints are linked alike and a link starts as
/// short as the fold allows. (Left to round-off, tube_1's two equidistant nodes went to the far
/// side of the flattened torus section: four of its ties drew 0.40-0.47 m in over
/// joints.closing_time_s against two for the other tubes, and pulled the torus's ring 0 in until
/// segments 23-21 collapsed.)
int nearestNode(const Assembly& as, int member, int id) {
  const MemberMesh& mm = as.members[static_cast<size_t>(member)];
  const Vec3 x = as.unstressed.col(id), stowed = as.folded.col(id);
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = mm.first_node; i < mm.first_node + mm.num_nodes; ++i) {
    const double d = (as.unstressed.col(i) - x).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  const double reach = std::sqrt(best_d) + 1e-9;
  int other = best;
  for (int i = mm.first_node; i < mm.first_node + mm.num_nodes; ++i) {
    if ((as.unstressed.col(i) - x).norm() > reach) continue;
    if ((as.folded.col(i) - stowed).norm() < (as.folded.col(other) - stowed).norm()) other = i;
  }
  return other;
}

/// Rotation R minimising sum |R a_k - b_k|^2 over centred point sets (Kabsch).
Eigen::Matrix3d bestRotation(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b * a.transpose(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

/// The joint of an antenna tube's tip with the torus: a ball joint at one node P of the torus
/// section at the tube's azimuth, every tip node tied to P at its design distance.
///
/// Why a ball joint: the stowed tube comes down into the torus bent back by about 135 degrees
/// against its deployed direction. A joint that clamps the tip's direction to the torus section
/// (ties to several section nodes) would have to roll the pressurised torus section by as much
/// during the deployment, or start with its ties up to 0.47 m over length. Ties to one node hold
/// the tip ring's distances to P exactly whatever its rotation, so the stowed ties are exactly at
/// their design length, and the deployed joint is the design's.
/// The stowed tip ring (`tip_ring`, round, as the fold placed it) is turned as a rigid body onto
/// the design ring (best rotation R) and moved so that P sits where it sits in the design ring's
/// frame; P is the section node that puts the tip nearest `target`. Returns the tip centre, with
/// the pivot (index into `section`) and the rigid map of the design ring (x -> centre + R (x - c_d)).
struct TipJoint {
  int pivot = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 design_centre = Vec3::Zero();
  Vec3 centre = Vec3::Zero();
  Vec3 operator()(const Vec3& x) const { return centre + rotation * (x - design_centre); }
};

TipJoint tubeTipJoint(const MemberGeometry& tube, const Eigen::Matrix3Xd& tip_ring, const MemberGeometry& torus,
                      const IndexList& section, const Vec3& target) {
  const IndexList& tip = tube.rings.back();
  Eigen::Matrix3Xd design(3, static_cast<Eigen::Index>(tip.size()));
  for (size_t j = 0; j < tip.size(); ++j) design.col(static_cast<Eigen::Index>(j)) = tube.unstressed.col(tip[j]);
  TipJoint joint;
  joint.design_centre = design.rowwise().mean();
  const Vec3 stowed_centre = tip_ring.rowwise().mean();
  joint.rotation = bestRotation(design.colwise() - joint.design_centre, tip_ring.colwise() - stowed_centre);
  double best = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < section.size(); ++k) {
    const Vec3 centre = torus.folded.col(section[k]) - joint.rotation * (torus.unstressed.col(section[k]) - joint.design_centre);
    const double d = (centre - target).norm();
    if (d < best - 1e-12) best = d, joint.pivot = static_cast<int>(k), joint.centre = centre;
  }
  return joint;
}

void attachRigidBodies(const Scenario& sc, Assembly& as) {
  for (const auto& rb : sc.rigid_bodies) {
    const int member = as.memberIndex(rb.member);
    if (member < 0) throw ConfigError("rigid_bodies." + rb.name + ".member", rb.member, "a member name");
    const MemberMesh& mm = as.members[static_cast<size_t>(member)];
    RigidBodyAttachment body;
    body.name = rb.name;
    if (rb.attach == "tip_ring") {
      body.nodes = mm.rings.back();
    } else if (rb.attach == "base_ring") {
      body.nodes = mm.rings.front();
    } else {
      throw ConfigError("rigid_bodies." + rb.name + ".attach", rb.attach, "tip_ring or base_ring");
    }
    body.mass_kg = rb.mass_kg;
    body.radius_m = rb.radius_m;
    body.height_m = rb.height_m;
    as.rigid_bodies.push_back(body);
  }
}

void buildStandalone(const Scenario& sc, const FoldOptions& o, Assembly& as) {
  for (const auto& m : sc.members) {
    const int member = appendMember(as, m, geometry::buildStandaloneMember(m, o));
    if (m.type == MemberType::Tube && m.fix_base) {
      for (int id : as.members[static_cast<size_t>(member)].rings.front()) as.fixed_nodes.push_back(id);
    }
  }
}

void buildIae(const Scenario& sc, const FoldOptions& o, Assembly& as) {
  std::vector<const MemberParams*> tubes;
  const MemberParams* torus = nullptr;
  const MemberParams* lens = nullptr;
  int num_tori = 0, num_lenses = 0;
  for (const auto& m : sc.members) {
    if (m.type == MemberType::Tube) tubes.push_back(&m);
    if (m.type == MemberType::Torus) torus = &m, ++num_tori;
    if (m.type == MemberType::Lens) lens = &m, ++num_lenses;
  }
  if (tubes.size() != 3 || num_tori != 1 || num_lenses != 1) {
    throw ConfigError("members", toText(sc.members.size()) + " members",
                      "exactly 3 tubes, 1 torus and 1 lens for assembly iae_antenna");
  }
  const double big_r = torus->axis_radius_m;
  const double rb = o.base_circle_radius_m;
  // Unstressed layout: torus plane at z_t from the tube length.
  const double l_tube = tubes[0]->length_m;
  if (!(l_tube > big_r - rb)) throw ConfigError(tubes[0]->name + ".length_m", toText(l_tube), "longer than the torus axis radius");
  const double z_t = std::sqrt(l_tube * l_tube - (big_r - rb) * (big_r - rb));
  const Placement up = Placement::fromAxis(Vec3(0.0, 0.0, z_t), Vec3::UnitZ());
  MemberGeometry g_torus = geometry::torusUnstressed(*torus, up);
  MemberGeometry g_lens = geometry::lensUnstressed(*lens, up);

  // The torus height depends on where the tied tube tips sit relative to its vertex sections
  // (tubeTipShift), which does not depend on that height: a second pass places both.
  std::vector<MemberGeometry> g_tubes;
  std::vector<std::vector<Tie>> tube_ties;  // member-local ends (tube, torus), when folded
  double tube_top = 0.0, folded_axis_radius = big_r, tip_offset_z = 0.0;
  for (int attempt = 0; attempt < 2; ++attempt) {
    double next_offset_z = 0.0;
    // Folded torus at the bottom of the stowage, low vertices at the tube azimuths (vertex 0 on +x),
    // at the height where a Z-folded tube's last segment, coming down from its third crease level
    // with its first one, meets the vertex section (the tube tips are tied into it, see below).
    if (torus->fold.pattern == FoldPattern::Zigzag) {
      geometry::foldTorus(*torus, o, Placement::fromAxis(Vec3::Zero(), Vec3::UnitZ()), 0.0, g_torus);
      Vec3 vertex = Vec3::Zero();
      for (int id : g_torus.rings.front()) vertex += g_torus.folded.col(id) / static_cast<double>(g_torus.rings.front().size());
      const int k = tubes[0]->fold.pattern == FoldPattern::ZFold ? tubes[0]->fold.segments : 1;
      double lift = -g_torus.folded.row(2).minCoeff();
      if (k > 1) {
        const double ls = l_tube / k;
        const double r1 = rb + ls * (big_r - rb) / l_tube, z1 = ls * z_t / l_tube;
        const double reach = std::hypot(vertex.x(), vertex.y()) - (r1 + 2.0 * o.tube_fold_drift_m);
        if (reach > 0.0 && reach < ls) lift = z1 - std::sqrt(ls * ls - reach * reach) - tip_offset_z - vertex.z();
      }
      geometry::foldTorus(*torus, o, Placement::fromAxis(Vec3::Zero(), Vec3::UnitZ()), lift, g_torus);
      folded_axis_radius = torus->fold.folded_axis_radius_m;
      if (torus->fold.sides % 3 != 0 || (torus->fold.sides / 3) % 2 != 0) {
        throw ConfigError(torus->name + ".fold.sides", toText(torus->fold.sides), "a multiple of 6 (low vertices at the three tube azimuths)");
      }
    }
    // Folded tubes: Z-folds in their radial plane (fold axis tangential), see below.
    g_tubes.clear();
    tube_ties.clear();
    tube_top = 0.0;
    for (size_t i = 0; i < 3; ++i) {
      const MemberParams& m = *tubes[i];
      if (std::abs(m.length_m - l_tube) > 1e-9) throw ConfigError(m.name + ".length_m", toText(m.length_m), "the same length for all tubes");
      const double phi = 2.0 * kPi * static_cast<double>(i) / 3.0;
      const Vec3 er(std::cos(phi), std::sin(phi), 0.0), ephi(-std::sin(phi), std::cos(phi), 0.0);
      const Vec3 base = rb * er;
      const Vec3 top = big_r * er + z_t * Vec3::UnitZ();
      Placement p;
      p.origin = base;
      p.e3 = (top - base).normalized();
      p.e1 = ephi;
      p.e2 = p.e3.cross(p.e1);
      MemberGeometry g = geometry::tubeUnstressed(m, p);
      tube_ties.emplace_back();
      const int k = m.fold.pattern == FoldPattern::ZFold ? m.fold.segments : 1;
      if (k > 1) {
        // Band 0 continues the fixed round base along the design axis (base and first crease ring
        // aligned: the band is not twisted). The last segment comes down from the third crease into
        // the folded torus section at this azimuth, its tip ring where the ball joint's ties are at
        // their design length (tubeTipJoint); the third crease is tube_fold_drift_m x 2 further out than
        // the first, one segment length L_s from the tip; the bottom crease between the first and
        // the third is the lower intersection of the two circles of radius L_s (a vertical fold).
        // Every segment keeps its length L_s.
        const int sections = static_cast<int>(g_torus.rings.size());
        const IndexList& section = g_torus.rings[static_cast<size_t>(static_cast<int>(i) * sections / 3)];
        Vec3 target = Vec3::Zero();  // the section's centroid: the tip starts there
        for (int id : section) target += g_torus.folded.col(id) / static_cast<double>(section.size());
        Vec3 tip = target;
        const double ls = m.length_m / k;
        const Vec3 first = base + ls * p.e3;
        const double r1 = first.dot(er), z1 = first.z();
        const double r3 = r1 + 2.0 * o.tube_fold_drift_m;
        const MemberGeometry round = g;
        TipJoint joint;
        for (int pass = 0; pass < 4; ++pass) {  // the tip's direction depends on where it is
          const double r_tip = tip.dot(er), z_tip = tip.z();
          const double reach = r_tip - r3;
          if (k != 4 || !(reach > 0.0 && reach < ls)) {
            throw ConfigError(m.name + ".fold.segments", toText(k),
                              "4 segments for the iae_antenna layout, the last one reaching the folded torus axis radius " +
                                  toText(folded_axis_radius) + " m");
          }
          const double z3 = z_tip + std::sqrt(ls * ls - reach * reach);
          const Eigen::Vector2d p1(r1, z1), p3(r3, z3), mid = 0.5 * (p1 + p3);
          const double chord = (p3 - p1).norm();
          Eigen::Vector2d perp((p3 - p1).y(), -(p3 - p1).x());
          perp.normalize();
          if (perp.y() > 0.0) perp = -perp;  // the lower (bottom) fold
          const Eigen::Vector2d p2 = mid + std::sqrt(ls * ls - 0.25 * chord * chord) * perp;
          std::vector<Vec3> v{base, first, p2.x() * er + p2.y() * Vec3::UnitZ(), r3 * er + z3 * Vec3::UnitZ(), tip};
          geometry::FoldOptions tube_options = o;
          tube_options.tube_crease_gap_ratio = o.antenna_tube_crease_gap_ratio;
          g = round;
          geometry::foldTube(m, tube_options, v, ephi, g);
          const IndexList& ring = g.rings.back();
          Eigen::Matrix3Xd tip_ring(3, static_cast<Eigen::Index>(ring.size()));
          for (size_t j = 0; j < ring.size(); ++j) tip_ring.col(static_cast<Eigen::Index>(j)) = g.folded.col(ring[j]);
          joint = tubeTipJoint(g, tip_ring, g_torus, section, target);
          tip = joint.centre;
        }
        // The tip ring exactly where its ties are at their design length (the last pass moved it
        // by under a millimetre from where the fold put it).
        for (int id : g.rings.back()) g.folded.col(id) = joint(g.unstressed.col(id));
        if (i == 0) next_offset_z = tip.z() - target.z();
        const int pivot = section[static_cast<size_t>(joint.pivot)];
        std::vector<Tie> ties;
        for (int id : g.rings.back()) {
          ties.push_back(Tie{id, pivot, (g.unstressed.col(id) - g_torus.unstressed.col(pivot)).norm(), m.name + "_torus"});
        }
        tube_ties.back() = ties;
      }
      tube_top = std::max(tube_top, g.folded.row(2).maxCoeff());
      g_tubes.push_back(g);
    }
    tip_offset_z = next_offset_z;
  }
  if (lens->fold.pattern == FoldPattern::LensFold || lens->fold.pattern == FoldPattern::LensPleat) {
    const Placement axis = Placement::fromAxis(Vec3::Zero(), Vec3::UnitZ());
    if (lens->fold.pattern == FoldPattern::LensFold) {
      geometry::foldLens(*lens, o, axis, g_lens);
    } else {
      geometry::pleatLens(*lens, o, axis, g_lens);
    }
    const double lift = tube_top + o.stowage_clearance_m - g_lens.folded.row(2).minCoeff();
    g_lens.folded.row(2).array() += lift;
  }
  // Append in scenario order.
  std::map<const MemberParams*, int> index;
  size_t tube_counter = 0;
  for (const auto& m : sc.members) {
    if (m.type == MemberType::Tube) index[&m] = appendMember(as, m, g_tubes[tube_counter++]);
    if (m.type == MemberType::Torus) index[&m] = appendMember(as, m, g_torus);
    if (m.type == MemberType::Lens) index[&m] = appendMember(as, m, g_lens);
  }
  const int torus_member = index[torus];
  // Joints: fixed round bases, tube-top ties to the torus, joint frames.
  for (size_t i = 0; i < tubes.size(); ++i) {
    const MemberParams* t = tubes[i];
    const MemberMesh& mm = as.members[static_cast<size_t>(index[t])];
    for (int id : mm.rings.front()) as.fixed_nodes.push_back(id);
    const std::string joint = t->name + "_torus";
    if (!tube_ties[i].empty()) {  // folded: the ball joint of tubeTipJoint
      const int torus0 = as.members[static_cast<size_t>(torus_member)].first_node;
      for (const Tie& local : tube_ties[i]) as.ties.push_back(Tie{local.node_a + mm.first_node, local.node_b + torus0, local.rest_length_m, joint});
    } else {
      for (int id : mm.rings.back()) {
        const int other = nearestNode(as, torus_member, id);
        as.ties.push_back(Tie{id, other, (as.unstressed.col(id) - as.unstressed.col(other)).norm(), joint});
      }
    }
    as.joints.push_back(JointFrame{t->name + "_base", mm.rings.front(), mm.rings[1]});
    as.joints.push_back(JointFrame{joint, mm.rings.back(), mm.rings[mm.rings.size() - 2]});
  }
  // Cables: reflector rim to the nearest torus node.
  const MemberMesh& lm = as.members[static_cast<size_t>(index[lens])];
  const IndexList& rim = lm.rings[static_cast<size_t>(geometry::lensRingCount(*lens))];
  const double area = 0.25 * kPi * sc.cable_material.diameter_m * sc.cable_material.diameter_m;
  for (int id : rim) {
    const int other = nearestNode(as, torus_member, id);
    as.cables.push_back(CableElement{id, other, (as.unstressed.col(id) - as.unstressed.col(other)).norm(), area,
                                     sc.cable_material.youngs_modulus_pa, sc.cable_material.density_kg_m3});
  }
}

/// Restraint cords of every lens: each rim node to the reflector's and the canopy's apex, at their
/// stowed distance (a rim node cannot be drawn further out than it was stowed, whatever the rest
/// of the rim does; cords across the rim alone let the rim slide off-centre as a whole).
void addLensRestraints(const Scenario& sc, Assembly& as) {
  const double area = 0.25 * kPi * sc.cable_material.diameter_m * sc.cable_material.diameter_m;
  for (const MemberParams& m : sc.members) {
    if (m.type != MemberType::Lens) continue;
    const MemberMesh& mm = as.members[static_cast<size_t>(as.memberIndex(m.name))];
    const IndexList& rim = mm.rings[static_cast<size_t>(geometry::lensRingCount(m))];
    for (int apex : {mm.rings.front().front(), mm.rings.back().front()}) {
      for (int id : rim) {
        as.restraints.push_back(CableElement{id, apex, (as.folded.col(id) - as.folded.col(apex)).norm(), area,
                                             sc.cable_material.youngs_modulus_pa, sc.cable_material.density_kg_m3});
      }
    }
  }
}

}  // namespace

Assembly buildAssembly(const Scenario& scenario) { return buildAssembly(scenario, geometry::FoldOptions{}); }

Assembly buildAssembly(const Scenario& sc, const geometry::FoldOptions& o) {
  Assembly as;
  as.name = sc.name;
  as.unstressed.resize(3, 0);
  as.folded.resize(3, 0);
  as.triangles.resize(3, 0);
  as.triangle_member.resize(0);
  as.triangle_compartment.resize(0);
  for (const auto& kv : sc.materials) {
    MembraneMaterial mat = kv.second;
    mat.name = kv.first;
    as.materials.push_back(mat);
  }
  if (as.materials.empty()) throw ConfigError("materials", "{}", "at least one membrane material");
  if (sc.assembly == AssemblyLayout::IaeAntenna) {
    buildIae(sc, o, as);
  } else {
    buildStandalone(sc, o, as);
  }
  attachRigidBodies(sc, as);
  if (sc.joints.lens_restraint_release_s > 0.0) addLensRestraints(sc, as);
  return as;
}

}  // namespace core
}  // namespace inflatable_deployment
