cmake_minimum_required(VERSION 3.10)
project(inflatable_deployment CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Our own code builds warning-free; system headers are included as SYSTEM below.
set(IDP_WARNINGS -Wall -Wextra -Werror)

find_package(catkin REQUIRED COMPONENTS
  roscpp std_msgs std_srvs geometry_msgs visualization_msgs diagnostic_msgs rosgraph_msgs
  tf2 tf2_ros tf2_msgs message_generation)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)

add_message_files(FILES
  CompartmentState.msg CompartmentStateArray.msg ValveState.msg ValveCommand.msg DeploymentStatus.msg)
add_service_files(FILES SetValve.srv ListValves.srv)
generate_messages(DEPENDENCIES std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES inflatable_deployment_core inflatable_deployment_ros
  CATKIN_DEPENDS roscpp std_msgs std_srvs geometry_msgs visualization_msgs diagnostic_msgs
                 rosgraph_msgs tf2 tf2_ros tf2_msgs message_runtime
  DEPENDS EIGEN3)

# ---------------------------------------------------------------------------------------------
# Core: ROS-free physics and geometry (Eigen, yaml-cpp, OpenMP only).
file(GLOB_RECURSE IDP_CORE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/core/*.cpp)
add_library(inflatable_deployment_core ${IDP_CORE_SOURCES})
target_include_directories(inflatable_deployment_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(inflatable_deployment_core SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR} ${YAML_CPP_INCLUDE_DIR})
target_compile_options(inflatable_deployment_core PRIVATE ${IDP_WARNINGS})
target_link_libraries(inflatable_deployment_core PUBLIC ${YAML_CPP_LIBRARIES} OpenMP::OpenMP_CXX Threads::Threads)
# Eigen's own OpenMP (its matrix products split over omp_get_max_threads() threads) made the
# folded geometry depend on the thread count at build time (the fold solves' products: 1e-8 m,
# and so the whole chaotic trajectory after it): off, for results that are the same on any
# machine and thread count. Public, so that every target instantiates Eigen the same way.
target_compile_definitions(inflatable_deployment_core PUBLIC EIGEN_DONT_PARALLELIZE)

# ---------------------------------------------------------------------------------------------
# ROS layer: converts core state to messages and messages to commands.
file(GLOB_RECURSE IDP_ROS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ros/*.cpp)
add_library(inflatable_deployment_ros ${IDP_ROS_SOURCES})
target_include_directories(inflatable_deployment_ros PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_include_directories(inflatable_deployment_ros SYSTEM PUBLIC ${catkin_INCLUDE_DIRS})
target_compile_options(inflatable_deployment_ros PRIVATE ${IDP_WARNINGS})
target_link_libraries(inflatable_deployment_ros PUBLIC inflatable_deployment_core ${catkin_LIBRARIES})
add_dependencies(inflatable_deployment_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})

add_executable(deployment_node src/nodes/deployment_node.cpp)
target_compile_options(deployment_node PRIVATE ${IDP_WARNINGS})
target_link_libraries(deployment_node inflatable_deployment_ros)

add_executable(deploy_sim src/tools/deploy_sim.cpp)
target_compile_options(deploy_sim PRIVATE ${IDP_WARNINGS})
target_link_libraries(deploy_sim inflatable_deployment_core)

install(TARGETS inflatable_deployment_core inflatable_deployment_ros deployment_node deploy_sim
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# ---------------------------------------------------------------------------------------------
# Benchmarks (Google Benchmark), built with the package; run by scripts/bench.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB IDP_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
  foreach(src ${IDP_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${IDP_WARNINGS})
    target_link_libraries(${name} inflatable_deployment_core benchmark::benchmark)
  endforeach()
  # Optional Bullet soft-body peer of bench_step (scripts/bench installs libbullet-dev). CMake's
  # FindBullet module: Debian's BulletConfig.cmake gives a relative include path.
  find_package(Bullet MODULE QUIET)
  if(BULLET_FOUND AND TARGET bench_step)
    target_include_directories(bench_step SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
    target_link_libraries(bench_step ${BULLET_LIBRARIES})
  endif()
endif()

# ---------------------------------------------------------------------------------------------
# Tests: one gtest per test/core/test_*.cpp (core only, no ROS), rostests under test/ros/.
if(CATKIN_ENABLE_TESTING)
  file(GLOB IDP_CORE_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/core/test_*.cpp)
  foreach(src ${IDP_CORE_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE ${IDP_WARNINGS})
    target_compile_definitions(${name} PRIVATE
      IDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IDP_DEPLOY_SIM="$<TARGET_FILE:deploy_sim>")
    target_link_libraries(${name} inflatable_deployment_core ${GTEST_MAIN_LIBRARIES})
    add_dependencies(${name} deploy_sim)
  endforeach()

  # ROS-layer unit tests (no master): test/ros/test_*.cpp.
  file(GLOB IDP_ROS_UNIT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/test_*.cpp)
  foreach(src ${IDP_ROS_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    target_compile_options(${name} PRIVATE ${IDP_WARNINGS})
    target_compile_definitions(${name} PRIVATE IDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(${name} inflatable_deployment_ros ${GTEST_MAIN_LIBRARIES})
  endforeach()

  # The core must stay ROS-free: fail if any core file includes a ROS header.
  add_test(NAME core_is_ros_free
    COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${PROJECT_SOURCE_DIR}/test/check_core_ros_free.cmake)

  # rosbag: record:=true of the launch file leaves a bag with every topic, and it replays.
  add_test(NAME bag_record COMMAND ${PROJECT_SOURCE_DIR}/test/ros/bag_record.sh ${CATKIN_DEVEL_PREFIX}/setup.bash)
  set_tests_properties(bag_record PROPERTIES TIMEOUT 300)

  find_package(rostest REQUIRED)
  file(GLOB IDP_ROS_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/*.test)
  foreach(launch ${IDP_ROS_TESTS})
    get_filename_component(name ${launch} NAME_WE)
    add_rostest_gtest(${name} ${launch} ${PROJECT_SOURCE_DIR}/test/ros/${name}.cpp)
    target_compile_options(${name} PRIVATE ${IDP_WARNINGS})
    target_compile_definitions(${name} PRIVATE
      IDP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" IDP_DEPLOYMENT_NODE="$<TARGET_FILE:deployment_node>")
    target_link_libraries(${name} inflatable_deployment_ros ${GTEST_LIBRARIES})
    add_dependencies(${name} deployment_node)
  endforeach()
endif()
