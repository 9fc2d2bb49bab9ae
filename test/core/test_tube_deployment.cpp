// The validation tube (METHOD.md 1.6) deploying through DeploymentSession, refinement 1.
// - CreaseHoldsWhileTheBottomPressurises (on): the first 0.02 s, while the bottom compartment
//   fills. The crease used to be pre-stretched by 6 % and pressed to a 0.17 mm layer spacing
//   (h* = 84 um), and turned inside out in the first steps (77 crossings in the first 5 ms).
// - WholeRunWithoutCrossings: the whole 0.6 s (bottom fills, passage opens, top follows, the fold
//   opens to 180 deg) with no node passing through a triangle. Without the collision filter
//   (contact.collision_filter) this failed from about 0.025 s (tip-ring nodes through the crushed
//   wall below them, once the hinge moment swings the top segment with its 75.7 g tip column).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/session.hpp"

using namespace inflatable_deployment::core;

namespace {

struct RunSummary {
  long long crossings = 0;
  long long fold_overs = 0;
  double max_penetration_m = 0.0;
  double thickness_m = 0.0;
  double initial_angle_deg = 0.0;
  double min_angle_deg = 1e9;
  double max_angle_deg = 0.0;
  double final_gauge_pa[2] = {0.0, 0.0};
};

RunSummary runTube(double duration_s) {
  DeploymentSession s(loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/tube_validation.yaml",
                                       {parseOverride("integrator.threads=1"),
                                        parseOverride("integrator.duration_s=" + std::to_string(duration_s))}));
  const Model& model = s.model();
  EXPECT_EQ(model.assembly.hinges.size(), 1u);
  EXPECT_EQ(model.assembly.compartments.size(), 2u);
  const int nodes_per_ring = static_cast<int>(model.assembly.hinges.front().ring.size());
  const double ambient = model.scenario.gas.ambient_pressure_pa;
  RunSummary out;
  out.initial_angle_deg = model.assembly.hinges.front().initial_included_angle_deg;
  double next_print = 0.0;
  while (!s.finished() && s.step()) {
    const State& st = s.state();
    const double angle = st.hinge_included_angle_rad[0] * 180.0 / M_PI;
    out.min_angle_deg = std::min(out.min_angle_deg, angle);
    out.max_angle_deg = std::max(out.max_angle_deg, angle);
    out.max_penetration_m = std::max(out.max_penetration_m, st.contact.max_penetration_m);
    out.thickness_m = st.contact.thickness_m;
    // Where and when a crossing happens (the first crossing node of the step).
    if (st.contact.total_crossings > out.crossings) {
      const int node = st.contact.first_crossing_node;
      std::printf("t %.5f s: %lld crossing(s), first node %d (ring %d, position %d), angle %.1f deg\n", st.time_s,
                  st.contact.total_crossings - out.crossings, node, node / nodes_per_ring, node % nodes_per_ring, angle);
      out.crossings = st.contact.total_crossings;
    }
    if (st.time_s >= next_print) {
      std::printf("t %.3f s: included angle %.1f deg, gauge %.0f / %.0f Pa, active contacts %d\n", st.time_s, angle,
                  st.compartment_pressure[0] - ambient, st.compartment_pressure[1] - ambient, st.contact.active_contacts);
      next_print += 0.01;
    }
  }
  EXPECT_TRUE(s.finished()) << s.state().pause.reason;
  out.fold_overs = s.state().contact.total_fold_overs;
  for (int j = 0; j < 2; ++j) out.final_gauge_pa[j] = s.state().compartment_pressure[static_cast<size_t>(j)] - ambient;
  std::printf("end t %.3f s: angle %.1f .. %.1f deg, max penetration %.3g m (h* %.3g m), crossings %lld\n",
              s.state().time_s, out.min_angle_deg, out.max_angle_deg, out.max_penetration_m, out.thickness_m,
              out.crossings);
  return out;
}

}  // namespace

TEST(TubeDeployment, CreaseHoldsWhileTheBottomPressurises) {
  const RunSummary r = runTube(0.02);
  EXPECT_NEAR(r.initial_angle_deg, 40.0, 1e-9);
  EXPECT_EQ(r.crossings, 0);
  // Held, but not with margin yet: measured 0.38 mm of h* = 0.39 mm (the inner layers of the two
  // halves meeting in the concave corner of the crease).
  EXPECT_LT(r.max_penetration_m, r.thickness_m);
  // The derived contact thickness is a sensible fraction of the millimetre crease gap.
  EXPECT_GT(r.thickness_m, 0.2e-3);
  // The bottom fills; the fold does not collapse (a crease turning inside out closes the angle).
  EXPECT_GT(r.final_gauge_pa[0], 8e3);
  EXPECT_GT(r.min_angle_deg, 35.0);
}

TEST(TubeDeployment, WholeRunWithoutCrossings) {
  const RunSummary r = runTube(0.6);
  EXPECT_EQ(r.crossings, 0);
  // Fold-overs (a triangle flap folding over its neighbour at the crease as the fold snaps open,
  // left to the penalty, collision_filter.hpp) stay a handful: measured 5-12 events over the code
  // versions that reordered the impulses at the snap (docs/VALIDATION.md 1: 12). The bound, 2.5 x
  // the largest of those, leaves room for that reordering and fails on the regression this
  // guards: 101 fold-overs with the impulses' earlier floor of h*/100.
  EXPECT_LE(r.fold_overs, 30);
  std::printf("fold-overs %lld, max penetration %.3g m\n", r.fold_overs, r.max_penetration_m);
  // Both compartments reach the regulator's 31 kPa gauge. The inflated tube still breathes at the
  // end (volume +-2 %, pressure 31.5-34.2 kPa gauge over the last 0.2 s, period about 15 ms), and
  // the regulator only ever adds gas, so the final sample lies from the target to 10 % above it
  // (measured 33.2 kPa) - and the fold opens to within 5 deg of straight (measured 179.5 deg).
  for (int j = 0; j < 2; ++j) {
    EXPECT_GT(r.final_gauge_pa[j], 0.97 * 31e3) << "compartment " << j;
    EXPECT_LT(r.final_gauge_pa[j], 1.10 * 31e3) << "compartment " << j;
  }
  EXPECT_GT(r.max_angle_deg, 175.0);
}
