// Placeholder translation unit of the ROS layer until its converters land.
namespace inflatable_deployment {
namespace ros_interface {
const char* version() { return "0.1.0"; }
}  // namespace ros_interface
}  // namespace inflatable_deployment
