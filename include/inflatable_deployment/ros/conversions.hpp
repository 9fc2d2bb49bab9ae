#pragma once
/// @file conversions.hpp
/// The ROS layer only converts: core state -> messages (markers, compartments, joint frames,
/// status) and messages -> core requests. Static functions of (Model, State), no ROS handles.

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "inflatable_deployment/CompartmentStateArray.h"
#include "inflatable_deployment/DeploymentStatus.h"
#include "inflatable_deployment/ValveState.h"
#include "inflatable_deployment/core/session.hpp"
#include "inflatable_deployment/ros/node_params.hpp"

namespace inflatable_deployment {
namespace ros_interface {

struct MarkerOptions {
  std::string frame_id = "deployment_base";
  ColorBy color_by = ColorBy::Member;
  double pressure_scale_pa = 0.0;   ///< gauge pressure mapped to the top of the colour map [Pa]; 0 = max valve target
  double strain_scale = 0.01;       ///< Green strain mapped to the top of the colour map [-]
};

/// One TRIANGLE_LIST marker per member (ns "membrane", id = member index, 3 points and 3 equal
/// colours per triangle, identity pose, unit scale), one LINE_LIST for the cables (ns "cables")
/// and, for a scenario with lens restraint cords, one LINE_LIST for them (ns "restraints"; action
/// DELETE once they are cut at joints.lens_restraint_release_s).
visualization_msgs::MarkerArray toMarkerArray(const core::Model& model, const core::State& state,
                                              const MarkerOptions& options, const ros::Time& stamp);

/// Every compartment: pressure, temperature, gas mass, volume, flows.
CompartmentStateArray toCompartmentStates(const core::Model& model, const core::State& state,
                                          const std::string& frame_id, const ros::Time& stamp);

/// Every valve and its live setting, stamped `stamp`: max_mass_flow is ValveParams::massFlowLimit(),
/// the last run-time command's application time and stamp come from the state.
std::vector<ValveState> toValveStates(const core::Model& model, const core::State& state, const ros::Time& stamp);

/// One transform per fold hinge (child frame = hinge name) and per member joint (joint name),
/// parent `base_frame`: origin at the ring centroid, z along the member axis, x along the fold line.
std::vector<geometry_msgs::TransformStamped> toJointTransforms(const core::Model& model, const core::State& state,
                                                               const std::string& base_frame, const ros::Time& stamp);

/// Names of the frames toJointTransforms() publishes, in the same order.
std::vector<std::string> jointFrameNames(const core::Model& model);

/// A snake_case, tf-safe version of a name ("tube_hinge_0").
std::string frameName(const std::string& name);

/// Valve request from the service / topic fields; kind outside {0,1,2} gives an error message.
bool toValveRequest(const std::string& valve, int kind, double value, core::ValveRequest* request, std::string* error);

}  // namespace ros_interface
}  // namespace inflatable_deployment
