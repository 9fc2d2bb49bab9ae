/// The pressure-scaled contact penalty (contact_model.hpp, ContactTerm): with k derived, each
/// node's stiffness is
///   k_A = max( E t, min( 2 p_ref A_A / h*, kStableStiffnessFraction m_A / dt^2 ) ),
/// p_ref the largest regulator target (else supply) gauge pressure of the valves, A_A a third of
/// the node's unstressed triangles. Checked against that formula evaluated here from the
/// scenario's own numbers (valve pressures, mesh areas, masses, h*, dt), in all three regimes; and
/// a patch pressed by p_ref onto a fixed layer settles at the gap h* - p_ref A_A / k_A, h*/2 where
/// the pressure rule holds.

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <memory>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

namespace {

constexpr double kAmbient = 1000.0;          // [Pa]
constexpr double kRegulatorGauge = 20000.0;  // [Pa] the regulator's target above ambient
constexpr double kSupplyGauge = 30000.0;     // [Pa] the supply valve's pressure above ambient: p_ref
constexpr double kThicknessStar = 1e-3;      // h* [m], given
constexpr double kYoungs = 1e8, kFilm = 1e-4, kDensity = 1000.0;  // E t = 1e4 N/m, rho t = 0.1 kg/m^2

/// The scenario's valves: a regulator whose supply (200 kPa) is not its pressure, a supply valve
/// at p_ref, a mass-flow valve from a lower supply. p_ref = max(20, 30, 10) kPa gauge.
Scenario pressedScenario() {
  Scenario s;
  s.name = "pressed";
  s.gas.ambient_pressure_pa = kAmbient;
  ValveParams regulator;
  regulator.name = "regulator";
  regulator.mode = ValveMode::Regulator;
  regulator.supply_pressure_pa = 200000.0;
  regulator.target_pressure_pa = kAmbient + kRegulatorGauge;
  ValveParams supply;
  supply.name = "supply";
  supply.mode = ValveMode::Supply;
  supply.supply_pressure_pa = kAmbient + kSupplyGauge;
  ValveParams flow;
  flow.name = "flow";
  flow.mode = ValveMode::MassFlow;
  flow.supply_pressure_pa = kAmbient + 10000.0;
  s.valves = {regulator, supply, flow};
  s.contact.thickness_m = kThicknessStar;
  s.contact.stiffness_n_m = 0.0;  // derived: E t, pressure-scaled
  s.contact.collision_filter = false;
  return s;
}

/// A patch of 6 x 6 nodes, cells growing from 10 to 28 mm across (so the nodes' areas differ),
/// `height` m above z = 0, and under it one large fixed triangle whose vertices face no patch
/// triangle (so only the patch's nodes meet a triangle). Patch nodes first (0-35), then 36-38.
Assembly pressedAssembly(double height) {
  Assembly a = contact_test::emptyAssembly();
  a.materials[0].youngs_modulus_pa = kYoungs;
  a.materials[0].thickness_m = kFilm;
  a.materials[0].density_kg_m3 = kDensity;
  a.materials[0].poisson_ratio = 0.3;
  auto coordinate = [](int i) { return 0.01 * i + 0.0009 * i * i; };
  Positions patch;
  Triangles local;
  contact_test::gridMesh(6, 6, [&](int i, int j) { return Vec3(coordinate(i), coordinate(j), height); }, patch, local);
  contact_test::addMember(a, "patch", patch, local);
  Positions floor(3, 3);
  floor << -0.1, 0.4, -0.1,  //
      -0.1, -0.1, 0.4,       //
      0.0, 0.0, 0.0;
  Triangles one(3, 1);
  one << 0, 1, 2;
  contact_test::addMember(a, "floor", floor, one);
  for (int n = 36; n < 39; ++n) a.fixed_nodes.push_back(n);
  return a;
}

/// A third of each unstressed triangle's area, summed per node (written here from the mesh).
Eigen::VectorXd tributaryAreas(const Assembly& a) {
  Eigen::VectorXd area = Eigen::VectorXd::Zero(a.numNodes());
  for (int t = 0; t < a.triangles.cols(); ++t) {
    const Vec3 p = a.unstressed.col(a.triangles(0, t)), q = a.unstressed.col(a.triangles(1, t)), r = a.unstressed.col(a.triangles(2, t));
    const double third = 0.5 * (q - p).cross(r - p).norm() / 3.0;
    for (int v = 0; v < 3; ++v) area[a.triangles(v, t)] += third;
  }
  return area;
}

/// The rule of contact_model.hpp, from the test's own numbers.
double expectedStiffness(double area, double mass, double dt) {
  const double floor = kYoungs * kFilm;
  const double pressure = 2.0 * kSupplyGauge * area / kThicknessStar;
  const double cap = ContactModel::kStableStiffnessFraction * mass / (dt * dt);
  return std::max(floor, std::min(pressure, cap));
}

/// The force of p_ref on each patch node's area, straight down: the pressure load of a flat patch
/// lumped by the same thirds.
class PressOn : public ForceTerm {
 public:
  explicit PressOn(const Eigen::VectorXd& area) : area_(area) {}
  const char* name() const override { return "press"; }
  ForceKind kind() const override { return ForceKind::External; }
  double compute(StepContext&, Forces& force) override {
    for (int n = 0; n < 36; ++n) force(2, n) -= kSupplyGauge * area_[n];
    return 0.0;
  }

 private:
  Eigen::VectorXd area_;
};

}  // namespace

// The derived stiffness of every node against the rule, at a step chosen so that the three
// regimes all occur: the E t floor (small areas), the pressure rule 2 p_ref A / h*, and the
// 0.15 m / dt^2 cap (the masses are set per node here, an input of the rule, so that light nodes
// are capped). Exact to round-off (1e-12 relative: a sum of six areas and a few products). A
// given stiffness is used for every node, unscaled; without a valve the floor E t holds.
TEST(ContactPressurePenalty, NodeStiffnessFollowsTheRuleInAllThreeRegimes) {
  const Assembly a = pressedAssembly(0.01);
  Model model;
  model.assembly = a;
  model.scenario = pressedScenario();
  model.scenario.materials["test"] = a.materials[0];
  // Masses per node: 0.05 to 0.25 g, cycling, so that the cap falls above and below the pressure
  // rule for nodes of the same area.
  model.node_mass.resize(a.numNodes());
  for (int n = 0; n < a.numNodes(); ++n) model.node_mass[n] = 5e-5 * (1 + n % 5);
  ASSERT_DOUBLE_EQ(referenceGaugePressure(model.scenario), kSupplyGauge);
  ContactTerm term(model);
  ASSERT_TRUE(term.parameters().stiffness_derived);
  ASSERT_DOUBLE_EQ(term.parameters().stiffness_n_m, kYoungs * kFilm);
  const double dt = 4e-5;
  term.applyTimeStep(dt);
  const Eigen::VectorXd area = tributaryAreas(a);
  int floored = 0, pressure = 0, capped = 0;
  for (int n = 0; n < 36; ++n) {
    const double expected = expectedStiffness(area[n], model.node_mass[n], dt);
    EXPECT_NEAR(term.nodeStiffness(n), expected, 1e-12 * expected) << "node " << n;
    const double p = 2.0 * kSupplyGauge * area[n] / kThicknessStar, cap = ContactModel::kStableStiffnessFraction * model.node_mass[n] / (dt * dt);
    if (expected == kYoungs * kFilm) {
      ++floored;
    } else if (expected == p) {
      ++pressure;
    } else if (expected == cap) {
      ++capped;
    }
  }
  std::printf("regimes over the patch: %d floored at E t, %d by the pressure rule, %d capped\n", floored, pressure, capped);
  EXPECT_GE(floored, 1);
  EXPECT_GE(pressure, 1);
  EXPECT_GE(capped, 1);
  // A backward-Euler step caps every node at 0.15 m / dt^2, the E t floor included (a soft
  // constraint of the step, contact_term.hpp): min(max(E t, pressure rule), cap).
  const double implicit_dt = 10.0 * dt;
  term.timeStepChanged(implicit_dt, true);
  int floor_capped = 0;
  for (int n = 0; n < 36; ++n) {
    const double cap = ContactModel::kStableStiffnessFraction * model.node_mass[n] / (implicit_dt * implicit_dt);
    const double expected = std::min(std::max(kYoungs * kFilm, 2.0 * kSupplyGauge * area[n] / kThicknessStar), cap);
    EXPECT_NEAR(term.nodeStiffness(n), expected, 1e-12 * expected) << "node " << n;
    if (cap < kYoungs * kFilm) ++floor_capped;
  }
  EXPECT_EQ(floor_capped, 36);  // at 10 dt the cap is below E t everywhere
  // Back to explicit steps: the rule again.
  term.timeStepChanged(dt, false);
  for (int n = 0; n < 36; ++n) EXPECT_NEAR(term.nodeStiffness(n), expectedStiffness(area[n], model.node_mass[n], dt), 1e-12 * kYoungs * kFilm) << n;
  // A given stiffness is not scaled.
  Model given = model;
  given.scenario.contact.stiffness_n_m = 777.0;
  ContactTerm fixed(given);
  fixed.applyTimeStep(dt);
  for (int n = 0; n < 36; ++n) EXPECT_EQ(fixed.nodeStiffness(n), 777.0) << n;
  // Without a valve there is no reference pressure: E t everywhere.
  Model closed = model;
  closed.scenario.valves.clear();
  ContactTerm plain(closed);
  plain.applyTimeStep(dt);
  for (int n = 0; n < 36; ++n) EXPECT_EQ(plain.nodeStiffness(n), kYoungs * kFilm) << n;
}

// The patch, pressed by p_ref on each node's area, settles on the fixed triangle where each node's
// penalty holds its load: k_A (h* - gap) = p_ref A_A, so gap = h* - p_ref A_A / k_A, and h*/2 for
// every node under the pressure rule (the patch's interior: k_A = 2 p_ref A_A / h*), more for the
// floored corners and edges. The membrane couples the nodes only through the patch's bending out
// of its plane by the 0.1 mm between those gaps (strain 1e-5, forces 1e-6 of the load), and the
// damping settles the motion: 1e-3 of the penetration is the tolerance.
TEST(ContactPressurePenalty, PressedPatchSettlesAtTheGapTheRulePredicts) {
  Assembly a = pressedAssembly(1.5 * kThicknessStar);
  Scenario scenario = pressedScenario();
  scenario.materials["test"] = a.materials[0];
  scenario.integrator.time_step_s = 1e-5;  // below the membrane's limit (3e-5 s); sets the cap
  scenario.contact.damping_ratio = 0.7;
  scenario.damping.mass_proportional_ratio = 0.5;  // about critical for the contact's 3.9 kHz
  scenario.damping.reference_frequency_hz = 3900.0;
  auto model = std::make_shared<const Model>(buildModel(scenario, a));
  Simulator sim(model);
  ContactTerm* contact = nullptr;
  for (auto& term : makeContactTerms(*model)) {
    if (!contact) contact = dynamic_cast<ContactTerm*>(term.get());
    sim.addTerm(std::move(term));
  }
  ASSERT_NE(contact, nullptr);
  const Eigen::VectorXd area = tributaryAreas(a);
  sim.addTerm(std::make_unique<PressOn>(area));
  State state;
  sim.reset(state);
  const double dt = sim.timeStep().step_s;
  ASSERT_DOUBLE_EQ(dt, 1e-5);
  for (int i = 0; i < 3000; ++i) ASSERT_TRUE(sim.step(state)) << state.pause.reason;
  EXPECT_LT(state.energy.kinetic, 1e-12);
  int at_half = 0;
  double worst = 0.0;
  for (int n = 0; n < 36; ++n) {
    const double k = expectedStiffness(area[n], model->node_mass[n], dt);
    ASSERT_NEAR(contact->nodeStiffness(n), k, 1e-12 * k) << n;
    const double penetration = kSupplyGauge * area[n] / k;
    const double gap = kThicknessStar - penetration;
    EXPECT_NEAR(state.node_position(2, n), gap, 1e-3 * penetration) << "node " << n;
    worst = std::max(worst, std::abs(state.node_position(2, n) - gap) / penetration);
    if (k == 2.0 * kSupplyGauge * area[n] / kThicknessStar) {
      ++at_half;
      EXPECT_NEAR(state.node_position(2, n), 0.5 * kThicknessStar, 1e-3 * penetration) << "node " << n;
    }
  }
  std::printf("%d of 36 nodes at h*/2 by the pressure rule; worst gap error %.3g of the penetration\n", at_half, worst);
  EXPECT_GE(at_half, 4);  // the interior
  EXPECT_EQ(state.contact.total_crossings, 0);
}
