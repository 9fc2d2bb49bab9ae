#pragma once
/// @file gravity.hpp
/// Uniform gravity (Scenario::gravity, off by default) on the lumped node masses, a Conservative
/// term: f_i = m_i g, potential -sum m_i g . x_i over the free nodes. The rigid bodies' own
/// masses (Model::node_point_mass) are left out here: the Simulator applies each body's weight
/// at the body's centre of mass (exact torque) and books its potential.

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/integrator.hpp"
#include "inflatable_deployment/core/model.hpp"

namespace inflatable_deployment {
namespace core {

class GravityTerm : public ForceTerm {
 public:
  explicit GravityTerm(const Model& model) { sum_.reserve(model.numNodes()); }
  const char* name() const override { return "gravity"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;

 private:
  ChunkedSum sum_;
};

}  // namespace core
}  // namespace inflatable_deployment
