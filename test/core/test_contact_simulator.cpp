/// Self-contact inside the real Simulator (simulator.hpp): a Kapton sheet falls under gravity
/// onto a fixed one with the default contact parameters (h* and k derived), membrane from
/// buildModel. It comes to rest about h* above, never crosses, and the energy balance with the
/// contact potential booked as potential holds.

#include <gtest/gtest.h>

#include <memory>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

TEST(ContactSimulator, SheetFallsOntoAFixedSheetAndRestsAboutHStarAbove) {
  const double spacing = 0.05, gap = 0.02;
  const int n = 8;
  Assembly a = contact_test::emptyAssembly();
  Positions x;
  Triangles t;
  contact_test::gridMesh(n, n, [&](int i, int j) { return Vec3(i * spacing, j * spacing, 0.0); }, x, t);
  contact_test::addMember(a, "lower", x, t);
  contact_test::gridMesh(
      n - 2, n - 2, [&](int i, int j) { return Vec3(0.065 + i * spacing, 0.06 + j * spacing, gap); }, x, t, true);
  contact_test::addMember(a, "upper", x, t);
  for (int k = 0; k < n * n; ++k) a.fixed_nodes.push_back(k);

  Scenario scenario;
  scenario.name = "contact_drop";
  scenario.materials["test"] = a.materials[0];
  scenario.gravity.enabled = true;
  scenario.damping.mass_proportional_ratio = 0.5;  // c / m = 2 x 0.5 x 2 pi 5 Hz = 31 1/s
  scenario.damping.reference_frequency_hz = 5.0;
  auto model = std::make_shared<const Model>(buildModel(scenario, a));
  Simulator sim(model);
  for (auto& term : makeContactTerms(*model)) sim.addTerm(std::move(term));
  const ContactTerm* contact = dynamic_cast<const ContactTerm*>(sim.findTerm("contact"));
  ASSERT_NE(contact, nullptr);
  const double thickness = contact->parameters().thickness_m;
  EXPECT_NEAR(thickness, 0.5 * gap, 1e-12);  // derived: half the folded layer spacing

  State state;
  sim.reset(state);
  double min_gap = 1e9, worst_balance = 0.0;
  int max_active = 0;
  while (state.time_s < 0.25 && sim.step(state)) {
    if (state.contact.candidate_pairs > 0) min_gap = std::min(min_gap, state.contact.min_gap_m);
    max_active = std::max(max_active, state.contact.active_contacts);
    ASSERT_EQ(state.contact.crossings, 0) << "t = " << state.time_s;
    if (state.steps > 10) worst_balance = std::max(worst_balance, state.energy.balance_relative_error);
  }
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  EXPECT_EQ(state.contact.total_crossings, 0);
  EXPECT_GT(max_active, 20);
  EXPECT_GT(min_gap, 0.3 * thickness);
  // Resting: weight per pair m g << k h*, so the gap is h* less a little.
  const Eigen::RowVectorXd z = state.node_position.block(2, n * n, 1, (n - 2) * (n - 2));
  EXPECT_GT(z.minCoeff(), 0.8 * thickness);
  EXPECT_LT(z.maxCoeff(), 1.2 * thickness);
  EXPECT_GT(state.energy.contact, 0.0);
  // Contact at k = E t on a node of mass m: omega dt = sqrt(k / m) dt ~ 0.5 at the membrane's
  // stable step (stable, < 2), so the central-difference energy error during impacts is of the
  // order of (omega dt)^2 / 8 ~ 3 % (measured 2.4 %), and the books close again at rest.
  EXPECT_LT(worst_balance, 0.05);
  EXPECT_LT(state.energy.balance_relative_error, 0.01);
  std::printf("h* %.4g m, k %.4g N/m, dt %.3g s, min gap %.4g m, mean rest gap %.5g m, worst balance error %.3g, final %.3g\n",
              thickness, contact->parameters().stiffness_n_m, sim.timeStep().step_s, min_gap, z.mean(), worst_balance, state.energy.balance_relative_error);
}
