// ROS layer without a master: the MarkerArray of the stowed antenna (one membrane marker per
// member, the 24 cables, the 48 lens restraint cords until they are cut).
#include <gtest/gtest.h>

#include <string>

#include "inflatable_deployment/core/geometry/build_assembly.hpp"
#include "inflatable_deployment/core/model.hpp"
#include "inflatable_deployment/core/scenario_loader.hpp"
#include "inflatable_deployment/core/simulator.hpp"
#include "inflatable_deployment/ros/conversions.hpp"

using namespace inflatable_deployment;

namespace {
const visualization_msgs::Marker* find(const visualization_msgs::MarkerArray& a, const std::string& ns) {
  for (const auto& m : a.markers) {
    if (m.ns == ns) return &m;
  }
  return nullptr;
}
}  // namespace

TEST(Conversions, AntennaMarkersShowCablesAndRestraintsUntilCut) {
  const core::Scenario scenario = core::loadScenarioFile(std::string(IDP_SOURCE_DIR) + "/config/iae_antenna.yaml");
  ASSERT_GT(scenario.joints.lens_restraint_release_s, 0.0);
  auto model = std::make_shared<const core::Model>(core::buildModel(scenario, core::buildAssembly(scenario)));
  core::Simulator sim(model);
  core::State state;
  sim.reset(state);
  const ros::Time stamp(1, 0);
  const visualization_msgs::MarkerArray stowed = ros_interface::toMarkerArray(*model, state, ros_interface::MarkerOptions{}, stamp);
  int membranes = 0;
  for (const auto& m : stowed.markers) membranes += m.ns == "membrane" ? 1 : 0;
  EXPECT_EQ(membranes, 5);
  const auto* cables = find(stowed, "cables");
  ASSERT_NE(cables, nullptr);
  EXPECT_EQ(cables->points.size(), 2u * 24u);
  const auto* cords = find(stowed, "restraints");
  ASSERT_NE(cords, nullptr);
  EXPECT_EQ(cords->type, visualization_msgs::Marker::LINE_LIST);
  EXPECT_EQ(cords->action, visualization_msgs::Marker::ADD);
  ASSERT_EQ(cords->points.size(), 2u * 48u);
  const int rim_node = model->assembly.restraints.front().node_a;
  EXPECT_DOUBLE_EQ(cords->points[0].z, state.node_position(2, rim_node));
  state.time_s = scenario.joints.lens_restraint_release_s;  // cut
  const auto cut = ros_interface::toMarkerArray(*model, state, ros_interface::MarkerOptions{}, stamp);
  const auto* gone = find(cut, "restraints");
  ASSERT_NE(gone, nullptr);
  EXPECT_EQ(gone->action, visualization_msgs::Marker::DELETE);
  EXPECT_TRUE(gone->points.empty());
}
