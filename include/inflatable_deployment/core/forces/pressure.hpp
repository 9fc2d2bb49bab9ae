#pragma once
/// @file pressure.hpp
/// Gas pressure loads (METHOD.md section 4, Eq 10) and the gas network as one ForceTerm.
///
/// Each triangle of compartment j carries (P_j - P_ambient) A n, one third to each corner; each
/// virtual cap likewise through its fan (end thrust to the ring; the centroid's share spread
/// equally over the ring). A cap between compartments a and b therefore carries P_a - P_b net.
/// So f_i = sum_j (P_j - P_amb) dV_j/dx_i exactly, and pressure does the work the gas energy
/// equation removes. Passages' interfaces are virtual caps: no membrane load.
///
/// PressureTerm per structural step [t, t + dt] (METHOD.md section 8):
/// - prepare(): (first call: initialise the gas State if it is not), apply the due scheduled
///   valve commands and the queued ones, apply the passage law, remember P(t), advance the gas
///   over dt by RK4 (advanceGas) with V(t) and dV/dt of the previous step.
/// - compute(): pressure forces at x(t) with P(t) (start-of-step pressures, consistent with the
///   central-difference work integral f(t) . (x(t+dt) - x(t-dt)) / 2). A compartment at its
///   minimum volume keeps its load, as every compartment: the floor is the gas's (P = m R T / V
///   stays finite when it is folded flat), and the membrane of a flat segment with gas in it is
///   pushed open. While the gas sees the floor it does not pay for that work: at most
///   (P - P_amb) (V_min - V) each time a compartment opens through it, 0.05 J for a flat tube
///   segment of the antenna at 23.6 kPa (the structural balance books the work as always).
/// - finish(): volumes V(t + dt) from the new positions, dV/dt = (V(t+dt) - V(t)) / dt, P, T.
///   The gas step followed V(t) + dV/dt_prev dt; the O(dt^2) gap to the measured V(t + dt) is
///   closed isentropically (U *= (V_predicted / V_measured)^(k-1)), so the gas does exactly the
///   volume work of the actual path and the energy balance does not drift.
///
/// @code
///   ValveCommandQueue queue;
///   auto pressure = std::make_unique<PressureTerm>(model, &queue);
///   initializeGasState(pressure->gasModel(), model.assembly.folded, state);  // optional
///   // Simulator: pressure->prepare(ctx); pressure->compute(ctx, buffer); ...; pressure->finish(ctx);
/// @endcode

#include <vector>

#include "inflatable_deployment/core/force_term.hpp"
#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/gas/gas_network.hpp"
#include "inflatable_deployment/core/gas/valve_commands.hpp"

namespace inflatable_deployment {
namespace core {

struct Model;

/// Adds sum_j gauge_j dV_j/dx to `force` (3 x num_nodes) for gauge pressures gauge_j =
/// P_j - P_amb [Pa] (num_compartments).
void addPressureForces(const GasModel& model, const Positions& x, const std::vector<double>& gauge_pressure_pa,
                       Forces& force);

class PressureTerm : public ForceTerm {
 public:
  /// Builds the gas network from the model (buildGasModel; throws ConfigError). `commands`
  /// (optional, not owned, must outlive the term) is drained in every prepare().
  explicit PressureTerm(const Model& model, ValveCommandQueue* commands = nullptr);
  /// With a ready-made gas network (tests, hand-built models).
  PressureTerm(GasModel gas_model, ValveCommandQueue* commands = nullptr);

  const char* name() const override { return "pressure"; }
  ForceKind kind() const override { return ForceKind::External; }
  void prepare(StepContext& ctx) override;
  double compute(StepContext& ctx, Forces& force) override;
  void finish(StepContext& ctx) override;
  /// The pressure loads of the step's compute() (gauge pressures frozen over the step) at x.
  bool implicitForce(const StepContext& ctx, const Positions& x, const Velocities& v, Forces& force, double& energy) override;
  /// Every pair of nodes of a cap ring (the cap's centroid spreads each fan triangle's load).
  void implicitCouplings(std::vector<std::pair<int, int>>& pairs) const override;

  const GasModel& gasModel() const { return gas_; }
  const GasStepReport& lastGasStep() const { return last_step_; }
  /// While suspended, prepare() applies neither the valve schedule nor queued commands (the
  /// session's initial relaxation: the valves stay as the reset left them).
  void suspendValves(bool suspended) { valves_suspended_ = suspended; }
  /// Messages of the commands rejected in the last prepare() (queue and schedule).
  const std::vector<std::string>& lastRejections() const { return rejections_; }

 private:
  bool gasStateReady(const State& state) const;

  GasModel gas_;
  ValveCommandQueue* commands_ = nullptr;
  GasWorkspace workspace_;
  GasStepReport last_step_;
  std::vector<std::string> rejections_;
  std::vector<double> load_gauge_pa_;   // P_j(t) - P_amb of the current step (num_compartments)
  double load_time_s_ = -1.0;           // time the load pressures refer to
  bool load_valid_ = false;
  bool valves_suspended_ = false;
  std::vector<double> new_volume_;      // scratch for finish()
};

}  // namespace core
}  // namespace inflatable_deployment
