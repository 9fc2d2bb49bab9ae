/// Self-contact inside the real Simulator (simulator.hpp): a Kapton sheet falls under gravity
/// onto a fixed one with the default contact parameters (h* and k derived), membrane from
/// buildModel. It settles at the static gap h* - M g / (N k), never crosses, and the energy balance with the
/// contact potential booked as potential holds.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "inflatable_deployment/core/contact/contact_term.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "test_contact_helpers.hpp"

using namespace inflatable_deployment::core;
using namespace inflatable_deployment::core::contact;

TEST(ContactSimulator, SheetFallsOntoAFixedSheetAndSettlesAtTheStaticGap) {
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

  // 1 s: the sheet bounces on the stiff, undamped penalty and the air (mass) damping settles it;
  // at 0.25 s it is still up to 0.12 mm above h* with 2e-3 of the fall's energy left as motion,
  // from 0.6 s on it chatters at about 1e-9 J.
  const double duration = 1.0;
  State state;
  sim.reset(state);
  double min_gap = 1e9, worst_balance = 0.0;
  int max_active = 0;
  while (state.time_s < duration && sim.step(state)) {
    if (state.contact.candidate_pairs > 0) min_gap = std::min(min_gap, state.contact.min_gap_m);
    max_active = std::max(max_active, state.contact.active_contacts);
    ASSERT_EQ(state.contact.crossings, 0) << "t = " << state.time_s;
    if (state.steps > 10) worst_balance = std::max(worst_balance, state.energy.balance_relative_error);
  }
  ASSERT_FALSE(state.pause.paused) << state.pause.reason;
  EXPECT_EQ(state.contact.total_crossings, 0);
  EXPECT_GT(max_active, 20);
  EXPECT_GT(min_gap, 0.3 * thickness);
  // Resting (statics): the upper sheet's weight M g is carried by its active contacts, each
  // k (h* - gap), so the gap is h* - M g / (N k) for N contacts of stiffness k; here M g / (N k)
  // is about 1e-8 m (1e-6 h*), far below what the settling leaves.
  const int first_upper = n * n, num_upper = (n - 2) * (n - 2);
  double upper_mass = 0.0;
  for (int k = first_upper; k < first_upper + num_upper; ++k) upper_mass += model->node_mass(k);
  const double weight = -scenario.gravity.acceleration_m_s2[2] * upper_mass;
  double stiffness = 1e300;
  for (int k = first_upper; k < first_upper + num_upper; ++k) stiffness = std::min(stiffness, contact->nodeStiffness(k));
  EXPECT_GT(state.contact.active_contacts, num_upper / 2);  // resting on its contacts, not in flight
  const double statics = thickness - weight / (std::max(1, state.contact.active_contacts) * stiffness);
  const Eigen::RowVectorXd z = state.node_position.block(2, first_upper, 1, num_upper);
  // Not bouncing: the motion left is below 1e-5 of the fall's potential energy M g (gap - h*)
  // (measured 6e-10 J, 6e-7 of it; 2e-3 at 0.25 s). The sheet's centre of mass then lies within
  // K / (M g) = 1e-7 m of its rest (below 1e-5 h*; asserted 1e-4 h*), and every node, still
  // chattering on and off its contact, within 1e-3 h* (measured 6.4e-6 m = 6.4e-4 h*; a sheet
  // still bouncing, as at 0.25 s, is 1.2e-2 h* above).
  const double fall = weight * (gap - thickness);
  EXPECT_LT(state.energy.kinetic, 1e-5 * fall);
  EXPECT_NEAR(z.mean(), statics, 1e-4 * thickness);
  EXPECT_LT((z.array() - statics).abs().maxCoeff(), 1e-3 * thickness);
  EXPECT_GT(state.energy.contact, 0.0);
  // Contact at k = E t on a node of mass m: omega dt = sqrt(k / m) dt ~ 0.5 at the membrane's
  // stable step (stable, < 2), so the central-difference energy error during impacts is of the
  // order of (omega dt)^2 / 8 ~ 3 % (measured 2.4 %), and the books close again at rest.
  EXPECT_LT(worst_balance, 0.05);
  EXPECT_LT(state.energy.balance_relative_error, 0.01);
  std::printf("h* %.4g m, k %.4g N/m, dt %.3g s, min gap %.4g m, rest gap - statics %.3g .. %.3g m (h* - statics %.3g m), "
              "kinetic %.3g J of the fall's %.3g J, worst balance error %.3g, final %.3g\n",
              thickness, stiffness, sim.timeStep().step_s, min_gap, z.minCoeff() - statics, z.maxCoeff() - statics, thickness - statics,
              state.energy.kinetic, fall, worst_balance, state.energy.balance_relative_error);
}
