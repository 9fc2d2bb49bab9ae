// deployment_node: live deployment simulation (see README for topics, services and parameters).
#include <ros/ros.h>
#include <stdlib.h>

#include "inflatable_deployment/core/errors.hpp"
#include "inflatable_deployment/ros/deployment_node.hpp"

int main(int argc, char** argv) {
  ::setenv("OMP_WAIT_POLICY", "PASSIVE", 0);  // idle OpenMP workers sleep (see deploy_sim)
  ros::init(argc, argv, "deployment_node");
  ros::NodeHandle nh;
  ros::NodeHandle private_nh("~");
  std::unique_ptr<inflatable_deployment::ros_interface::DeploymentNode> node;
  try {
    const auto params = inflatable_deployment::ros_interface::readParameters(private_nh);
    node = std::make_unique<inflatable_deployment::ros_interface::DeploymentNode>(nh, private_nh, params);
  } catch (const inflatable_deployment::core::ConfigError& e) {
    ROS_FATAL("deployment_node: configuration error: %s", e.what());
    return 2;
  } catch (const inflatable_deployment::core::Error& e) {
    ROS_FATAL("deployment_node: cannot start: %s", e.what());
    return 3;
  }
  node->start();
  ros::AsyncSpinner spinner(2);  // services never wait behind the publishers
  spinner.start();
  ros::waitForShutdown();
  node->stop();
  return 0;
}
