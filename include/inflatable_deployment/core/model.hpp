#pragma once
/// @file model.hpp
/// The immutable half of the MuJoCo-style split: the compiled model of a run, built once from a
/// Scenario and its Assembly. Nothing here changes during a run (see State for what does).

#include <Eigen/Core>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/scenario.hpp"

namespace inflatable_deployment {
namespace core {

struct Model {
  Scenario scenario;               ///< the validated scenario the model was built from
  Assembly assembly;               ///< global mesh, compartments, hinges, cables, ties
  Eigen::VectorXd node_mass;       ///< lumped mass per node (Eq 7 + cables + point masses) [kg] (num_nodes)

  int numNodes() const { return assembly.numNodes(); }
};

}  // namespace core
}  // namespace inflatable_deployment
