// IAE antenna (METHOD.md 1.5) at t = 0: the folded start the gas network, the pressure load and
// the membrane see.
// Every compartment's volume as the gas network builds it (its triangles and signed caps)
// equals the geometry's (the assembly's compartment), folded and unstressed, and is positive
// folded; unstressed, the tubes' and the torus's equal the closed forms of their polyhedral meshes
// (a hexagonal prism; 24 polygonal sides of the torus, Pappus on the mesh).
// (The membrane's folded energy against its recomputation: FoldedMembersStoreOnlyTheirResidual.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "inflatable_deployment/core/contact/contact_model.hpp"
#include "inflatable_deployment/core/forces/cable.hpp"
#include "inflatable_deployment/core/forces/membrane.hpp"
#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/geometry/mesh_measures.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"
#include "test_a_membrane_energy.hpp"

using namespace inflatable_deployment::core;

TEST(AntennaDeployment, FoldedStartVolumesAgreeWithTheGeometryAndTheClosedForms) {
  const Scenario scenario = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  const Assembly assembly = buildAssembly(scenario);
  const Model model = buildModel(scenario, assembly);
  printFoldReports(std::cout, foldReports(assembly, 0.01));
  MembraneTerm membrane(model);
  Forces f = Forces::Zero(3, model.numNodes());
  const double e = membrane.computeForces(model, assembly.folded, f);
  std::cout << "membrane energy folded " << e << " J\n";
  for (const auto& mem : assembly.members) {
    double em = 0.0;
    for (int t = mem.first_triangle; t < mem.first_triangle + mem.num_triangles; ++t) em += membrane.triangleEnergy()(t);
    std::cout << mem.name << " strain energy " << em << " J\n";
  }
  const GasModel gas = buildGasModel(scenario, assembly);
  ASSERT_EQ(gas.compartments.size(), assembly.compartments.size());
  const double hexagon = 1.5 * std::sqrt(3.0) * 0.06 * 0.06;
  const double torus_side = 24 * std::sin(2.0 * kPi / 24) * 3.625 * 1.5 * std::sqrt(3.0) * 0.125 * 0.125 / 24.0;
  for (size_t j = 0; j < gas.compartments.size(); ++j) {
    const int c = static_cast<int>(j);
    const double folded = compartmentVolume(gas.compartments[j], assembly.folded);
    const double unstressed = compartmentVolume(gas.compartments[j], assembly.unstressed);
    std::cout << gas.compartments[j].name << " V_folded " << folded << " V_unstressed " << unstressed << " design "
              << gas.compartments[j].design_volume_m3 << "\n";
    // The same signed tetrahedra summed over two lists: round-off of terms up to |x|^3 ~ 1e3 m^3
    // for the antenna's 8 m coordinates, 1e-12 m^3 absolute.
    EXPECT_NEAR(folded, compartmentVolume(assembly, c, assembly.folded), 1e-12 + 1e-12 * std::abs(folded)) << gas.compartments[j].name;
    EXPECT_NEAR(unstressed, compartmentVolume(assembly, c, assembly.unstressed), 1e-12 + 1e-12 * unstressed) << gas.compartments[j].name;
    EXPECT_GT(folded, 0.0) << gas.compartments[j].name;
    const size_t member = static_cast<size_t>(assembly.compartments[j].member);
    const MemberType type = assembly.members[member].type;
    const bool paper_resolution = scenario.members[member].refinement == 1;
    if (type == MemberType::Tube && paper_resolution) {
      EXPECT_NEAR(unstressed, hexagon * 8.0498 / 4.0, 1e-12) << gas.compartments[j].name;
    }
    if (type == MemberType::Torus && paper_resolution) {
      EXPECT_NEAR(unstressed, torus_side, 1e-12) << gas.compartments[j].name;
    }
  }
  Forces fb = Forces::Zero(3, model.numNodes());
  std::cout << "ties " << model.ties.numBars() << " energy " << computeBarForces(model.ties, false, assembly.folded, fb, 0.0)
            << " excess max " << (model.ties.numBars() ? model.ties.bar_folded_excess.maxCoeff() : 0.0) << "\n";
  std::cout << "cables " << model.cables.numBars() << " energy "
            << computeBarForces(model.cables, true, assembly.folded, fb, 0.0) << "\n";
}

// The shipped antenna's fold, member by member (issue 3: state the bound and why), at paper
// resolution. Edge strains (max |eps|, RMS, max tensile) and the largest principal Green strain
// of the triangles, as foldReports gives them, against their recomputation here from the node
// positions (edge by edge, and the principal strains of each triangle's deformation gradient,
// test_a_membrane_energy.hpp), to round-off. Measured: tubes 0.44 % / 0.20 %, principal 3.1 % (the
// Z-fold's bands sheared by the crease gap, released by the initial relaxation before t = 0);
// torus 10.5 % / 7.8 %, principal -1e-5 (every side drawn slack on purpose: a straight flattened
// side cannot be isometric, so it is shortened rather than stretched); lens (lens_pleat) 16.2 % /
// 10.6 %, principal 5e-5 (pleats that keep the reflector a graph over its rim plane cannot give
// back the whole ring length; what is left is shortening, carried as slack). Bounds from the
// design, not from these measures: no member stretched by more than 0.1 % along an edge, and the
// torus and lens not by 0.1 % in any direction (slack by construction). Within each member no
// two non-adjacent triangles closer than the derived contact thickness h* (0.15 mm; measured
// tubes 0.29 mm, torus 2.5 mm, lens 0.30 mm), and no node of the whole assembly within h* of a
// triangle (the start-up check). The whole fold fits the stowage cylinder (radius 2 m, height
// 2.6 m); the torus axis at 1.8 m is test_geometry_antenna.cpp's.
TEST(AntennaDeployment, ShippedFoldBoundsPerMember) {
  const Scenario scenario = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  const Assembly assembly = buildAssembly(scenario);
  const auto reports = foldReports(assembly, 0.05);
  printFoldReports(std::cout, reports);
  const contact::ContactModel contact = contact::ContactModel::resolve(scenario.contact, assembly);
  std::printf("h* = %.4g m\n", contact.thickness_m);
  EXPECT_NO_THROW(contact::checkConfigurationFreeOfContact(contact, assembly));
  ASSERT_EQ(reports.size(), assembly.members.size());
  ASSERT_EQ(reports.size(), 5u);
  for (size_t m = 0; m < reports.size(); ++m) {
    const FoldReport& r = reports[m];
    const MemberMesh& mem = assembly.members[m];
    ASSERT_EQ(r.member, mem.name);
    // Recomputed: Green edge strains over the member's unique edges.
    const Eigen::Matrix2Xi edges = uniqueEdges(assembly.triangles.middleCols(mem.first_triangle, mem.num_triangles));
    double max_abs = 0.0, max_tensile = 0.0, sum2 = 0.0;
    for (int e = 0; e < edges.cols(); ++e) {
      const double l0 = (assembly.unstressed.col(edges(0, e)) - assembly.unstressed.col(edges(1, e))).norm();
      const double l = (assembly.folded.col(edges(0, e)) - assembly.folded.col(edges(1, e))).norm();
      const double eps = 0.5 * (l / l0 - 1.0) * (l / l0 + 1.0);
      max_abs = std::max(max_abs, std::abs(eps));
      max_tensile = std::max(max_tensile, eps);
      sum2 += eps * eps;
    }
    membrane_energy::EnergyParts parts;
    for (int t = mem.first_triangle; t < mem.first_triangle + mem.num_triangles; ++t) {
      membrane_energy::addTriangleEnergy(assembly, t, assembly.folded, assembly.materials[static_cast<size_t>(mem.material)],
                                         scenario.membrane.slack_residual_factor, scenario.membrane.wrinkling, parts);
    }
    // Strains of order 0.1 from differences of squared lengths of order 1-10 m^2: round-off 1e-14.
    EXPECT_NEAR(r.strain.max_abs, max_abs, 1e-12) << r.member;
    EXPECT_NEAR(r.strain.rms, std::sqrt(sum2 / static_cast<double>(edges.cols())), 1e-12) << r.member;
    EXPECT_NEAR(r.strain.max_tensile, max_tensile, 1e-12) << r.member;
    EXPECT_NEAR(r.strain.max_principal, parts.max_major_strain, 1e-12) << r.member;
    EXPECT_LT(r.strain.max_tensile, 1e-3) << r.member;
    EXPECT_GT(r.min_distance_m, contact.thickness_m) << r.member;
    if (mem.type != MemberType::Tube) {
      EXPECT_LT(r.strain.max_principal, 1e-3) << r.member;
    }
  }
  const Envelope e = envelope(assembly.folded);
  std::printf("stowage: radius %.4f m, height %.4f m\n", e.radius_m, e.height_m);
  EXPECT_LE(e.radius_m, 2.0);
  EXPECT_LE(e.height_m, 2.6);
}

// What the folded members store, against the unstressed mesh (the membrane term at the folded
// configuration, before the initial relaxation), against its recomputation from the node
// positions by another route (test_a_membrane_energy.hpp: deformation gradient, tensor SVK,
// tension field from the principal values), to round-off (1e-9 relative). Measured (the shipped
// slack_residual_factor, 1e-5): each tube
// 186 J (the Z-fold's crease bands sheared by the crease gap, released by the relaxation), torus
// 0.78 J, lens (lens_pleat) 3.6 J. The torus and the lens store only their slack residual:
// no triangle taut, and the energy is slack_residual_factor x the SVK energy of the same
// triangles plus, for the wrinkled ones, (1 - r) x their uniaxial part 1/2 A t E e1^2, which is at
// most 1/2 E t A_member e1_max^2 for the member's largest major principal strain e1_max (5e-5:
// 1 % of the lens's energy). A fold that stretched them (before session 8 the torus stored
// 32.6 kJ) fails both.
TEST(AntennaDeployment, FoldedMembersStoreOnlyTheirResidual) {
  const Scenario scenario = loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  const Assembly assembly = buildAssembly(scenario);
  const Model model = buildModel(scenario, assembly);
  MembraneTerm membrane(model);
  Forces f = Forces::Zero(3, model.numNodes());
  membrane.computeForces(model, assembly.folded, f);
  const double residual = scenario.membrane.slack_residual_factor;
  for (const auto& member : assembly.members) {
    const MembraneMaterial& material = assembly.materials[static_cast<size_t>(member.material)];
    double energy = 0.0, area = 0.0;
    membrane_energy::EnergyParts parts;
    for (int t = member.first_triangle; t < member.first_triangle + member.num_triangles; ++t) {
      energy += membrane.triangleEnergy()(t);
      membrane_energy::addTriangleEnergy(assembly, t, assembly.folded, material, residual, scenario.membrane.wrinkling, parts);
      const Vec3 a = assembly.unstressed.col(assembly.triangles(0, t)), b = assembly.unstressed.col(assembly.triangles(1, t)),
                 c = assembly.unstressed.col(assembly.triangles(2, t));
      area += 0.5 * (b - a).cross(c - a).norm();
    }
    std::printf("%s: folded membrane energy %.4g J, recomputed %.4g J (SVK %.4g J, in tension %.3g J; %d taut, %d wrinkled, %d slack; "
                "e1_max %.3g)\n",
                member.name.c_str(), energy, parts.total, parts.svk, parts.tension, parts.taut, parts.wrinkled, parts.slack,
                parts.max_major_strain);
    EXPECT_NEAR(energy, parts.total, 1e-9 * parts.total + 1e-12) << member.name;
    if (member.type != MemberType::Tube) {
      EXPECT_EQ(parts.taut, 0) << member.name;
      const double e1 = std::max(0.0, parts.max_major_strain);
      const double tension_bound = 0.5 * material.youngs_modulus_pa * material.thickness_m * area * e1 * e1;
      EXPECT_NEAR(energy, residual * parts.svk, tension_bound + 1e-9 * energy) << member.name;
    }
    EXPECT_LT(memberEdgeStrain(assembly, static_cast<int>(&member - &assembly.members[0]), assembly.folded).max_tensile,
              1e-3)
        << member.name;
  }
}

// Issue 6: through the contact-rich start (the stowed layers released, the torus and tubes
// pressurising) no node passes through a triangle. Paper resolution, 0.05 s (2,987 steps), the
// scenario as shipped (the stowed state relaxed first, integrator.relaxation_steps). Measured:
// 0 crossings, 0 fold-overs, 0 filter impulses, energy balance error 1.6 % (session 13, the
// pleated lens; session 12: 9 fold-overs, 0.58 %; session 4, with the
// tube tips tied 0.3 m off and 5 % mass damping: 0 fold-overs, 1.6 %; 6 with today's layout and
// that damping). Fold-overs are flaps turning over a shared edge or crease nodes passing their
// own fold line's triangles, the unresolved creases of the paper resolution (proximity_list.hpp):
// bounded here, the crossings must be none. Without the relaxation: 0 crossings but 160
// fold-overs (with session 4's lens_fold start, the stored 608 J collapsed the crease rings at up to 25 m/s).
// (Refinement 4, 9,578 nodes, over its first 5 ms, relaxed: 0 crossings, 0 fold-overs, 0.17 %;
// 74 s of wall time, so a documented run, docs/VALIDATION.md, not a unit test.)

// The same start on two threads (the term split, the proximity list's rebuilds shared: 596
// nodes) gives the one-thread run bit for bit, step by step (about 3,000 steps, three windows of
// the split's assignment).
TEST(AntennaDeployment, ContactRichStartWithoutCrossings) {
  const std::string file = std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml";
  DeploymentSession s(loadScenarioFile(file, {parseOverride("integrator.threads=1"), parseOverride("integrator.duration_s=0.05")}));
  DeploymentSession split(loadScenarioFile(file, {parseOverride("integrator.threads=2"), parseOverride("integrator.duration_s=0.05")}));
  ASSERT_TRUE(split.termSplit());
  while (!s.finished() && s.step()) {
    ASSERT_EQ(s.state().contact.crossings, 0) << "t = " << s.state().time_s;
    ASSERT_TRUE(split.step()) << split.state().pause.reason;
    ASSERT_TRUE((s.state().node_position.array() == split.state().node_position.array()).all()) << "t = " << s.state().time_s;
  }
  EXPECT_TRUE(split.finished());
  EXPECT_EQ(s.state().energy.balance_relative_error, split.state().energy.balance_relative_error);
  EXPECT_EQ(s.state().contact.total_collisions, split.state().contact.total_collisions);
  EXPECT_EQ(s.state().contact.list_rebuilds, split.state().contact.list_rebuilds);
  EXPECT_EQ(s.state().compartment_pressure, split.state().compartment_pressure);
  const State& st = s.state();
  ASSERT_FALSE(st.pause.paused) << st.pause.reason;
  EXPECT_EQ(st.contact.total_crossings, 0);
  EXPECT_LE(st.contact.total_fold_overs, 20);
  EXPECT_LT(st.energy.balance_relative_error, 0.05);
  std::printf("antenna 0.05 s: crossings %lld, fold-overs %lld, impulses %lld, impact-zone nodes %lld, energy balance %.3g\n",
              st.contact.total_crossings, st.contact.total_fold_overs, st.contact.total_collisions,
              st.contact.total_zone_nodes, st.energy.balance_relative_error);
}

// integrator.relaxation_steps: the stowed antenna settles by kinetic damping before t = 0 with its
// valves shut. Measured (session 13: the pleated lens, relaxation_scope member): 85 steps, 35
// kinetic-energy peaks, the folded configuration's 561 J of strain energy (tube bands sheared by
// their crease gap, 186 J per tube; torus 0.8 J; lens 3.6 J) down to 13.5 J (session 12, lens_fold
// and the global scope: 9,677 steps, 604 J -> 28 J). The run then starts at t = 0, at rest, from
// the relaxed positions, with the residual gas in the relaxed volumes, and goes on without a
// crossing node.
TEST(AntennaDeployment, InitialRelaxationSettlesTheStowedAntennaWithTheValvesShut) {
  const std::string file = std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml";
  DeploymentSession plain(loadScenarioFile(file, {parseOverride("integrator.threads=1"), parseOverride("integrator.relaxation_steps=0")}));
  ASSERT_TRUE(plain.step());
  const double stowed_strain = plain.state().energy.strain;
  DeploymentSession s(loadScenarioFile(file, {parseOverride("integrator.threads=1"), parseOverride("integrator.relaxation_steps=20000"),
                                              parseOverride("integrator.duration_s=0.02")}));
  const DeploymentSession::Relaxation& r = s.relaxation();
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.peaks, 3);
  EXPECT_LT(r.steps, 20000);
  EXPECT_LT(r.strain_after_j, 0.2 * stowed_strain) << "stowed " << stowed_strain << " J";
  const State& st = s.state();
  EXPECT_EQ(st.time_s, 0.0);
  EXPECT_EQ(st.steps, 0);
  EXPECT_TRUE(st.node_velocity.isZero(0.0));
  EXPECT_EQ(st.node_position, st.node_position_prev);
  EXPECT_GT((st.node_position - s.model().assembly.folded).cwiseAbs().maxCoeff(), 1e-4) << "the nodes moved";
  const GasParams& gas = s.scenario().gas;
  for (size_t j = 0; j < st.compartment_gas_mass.size(); ++j) {
    const double residual = gas.initial_pressure_pa * st.compartment_volume[j] / (gas.specific_gas_constant_j_kgk * gas.initial_temperature_k);
    EXPECT_NEAR(st.compartment_gas_mass[j], residual, 1e-9 * residual + 1e-15) << "compartment " << j << ": no gas went in";
  }
  for (double f : st.valve_open_fraction) EXPECT_EQ(f, 0.0);
  while (!s.finished() && s.step()) ASSERT_EQ(s.state().contact.crossings, 0) << "t = " << s.state().time_s;
  EXPECT_FALSE(s.state().pause.paused) << s.state().pause.reason;
  std::printf("relaxation: %d steps, %d peaks, strain %.1f J -> %.1f J\n", r.steps, r.peaks, stowed_strain, r.strain_after_j);
}

// The pressure on a flat compartment (METHOD.md 4; docs/VALIDATION.md 3, session 11). Session
// 10's pleated lens under the global relaxation (142 steps) left the two middle compartments of
// every tube at the gas's volume floor (1e-4 of their design volume, 2.28e-6 m^3); that fold is
// gone (session 13), so the start is rebuilt: lens_fold, the global relaxation stopped after 142
// steps (the middle compartments at 3.9e-5 and 6.3e-5 m^3) and the floor raised to 1e-4 m^3
// (gas.minimum_volume_m3), which puts all six at it. They must open as the gas comes in: each
// above 10 x the floor at 0.1 s (measured 0.0033-0.0039 m^3, 33-39 x, session 14). (Session 11, with the old
// start: 0.0021-0.0023 m^3; before the fix a compartment at the floor carried no load, and all
// six were still at the floor.) This start does not tell the fix apart: with session 11's clamp
// put back (session 14) the six open as well, 33-43 x (why was
// not examined). The fix's guard is the unit test
// Pressure.CompartmentClampedAtItsMinimumVolumeKeepsItsLoad, which fails with the clamp; this one
// checks, end to end, that the antenna's flat tube compartments open as the gas comes in.
TEST(AntennaDeployment, FlatTubeCompartmentsOpenUnderPressure) {
  DeploymentSession s(loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml",
                                       {parseOverride("integrator.threads=1"), parseOverride("integrator.duration_s=0.1"),
                                        parseOverride("members.lens.fold.pattern=lens_fold"),
                                        parseOverride("members.lens.fold.canopy_offset_m=0.001"),
                                        parseOverride("integrator.relaxation_scope=global"),
                                        parseOverride("integrator.relaxation_steps=142"),
                                        parseOverride("integrator.relaxation_tolerance=1e-12"),
                                        parseOverride("gas.minimum_volume_m3=1e-4")}));
  const Model& model = s.model();
  const GasModel gas = buildGasModel(model.scenario, model.assembly);
  std::vector<size_t> middle;
  for (size_t j = 0; j < gas.compartments.size(); ++j) {
    const std::string& name = gas.compartments[j].name;
    if (name.rfind("tube_", 0) == 0 && (name.back() == '1' || name.back() == '2')) middle.push_back(j);
  }
  ASSERT_EQ(middle.size(), 6u);
  int at_floor = 0;
  for (size_t j : middle) at_floor += s.state().compartment_volume[j] <= gas.compartments[j].minimum_volume_m3 ? 1 : 0;
  EXPECT_EQ(at_floor, 6) << "the start this test is about: the middle compartments folded flat";
  while (!s.finished() && s.step()) {
  }
  ASSERT_FALSE(s.state().pause.paused) << s.state().pause.reason;
  for (size_t j : middle) {
    const double v = s.state().compartment_volume[j], floor = gas.compartments[j].minimum_volume_m3;
    std::printf("%s at %.3f s: %.3g m^3 (%.0f x the floor), %.0f Pa\n", gas.compartments[j].name.c_str(), s.state().time_s, v,
                v / floor, s.state().compartment_pressure[j]);
    EXPECT_GT(v, 10.0 * floor) << gas.compartments[j].name;
  }
}
