#pragma once
/// @file tie.hpp
/// Ties: stiff bilateral springs joining members (Assembly::ties). Stiffness chosen by
/// buildModel(): k_tie = ModelOptions::tie_stiffness_factor (1) x the smaller over its two nodes of
/// the node's summed axial stiffness of incident membrane edges / the number of ties at the node,
/// so a node's ties together are as stiff as the membrane around it and never much faster than it; ties are in the stable-step estimate (integrator.hpp).

#include "inflatable_deployment/core/forces/cable.hpp"

namespace inflatable_deployment {
namespace core {

class TieTerm : public ForceTerm {
 public:
  const char* name() const override { return "tie"; }
  /// Reads of the state only positions, velocities, time and steps; writes none another term reads.
  bool standalone() const override { return true; }
  ForceKind kind() const override { return ForceKind::Conservative; }
  double compute(StepContext& ctx, Forces& force) override;
  double drivenWork() const override { return closing_.lastWork(); }
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;
  bool implicitStiffness(const StepContext& ctx, const Positions& x, const std::function<void(int, int, const Mat3&)>& add) override;

 private:
  BarClosingWork closing_;
};

}  // namespace core
}  // namespace inflatable_deployment
