#pragma once
/// @file gas_network.hpp
/// Time integration of the compartment network (METHOD.md section 3, Eq 9 corrected).
///
/// Per compartment j, state (m_j, U_j), with P_j = (k - 1) U_j / V_j, T_j = U_j / (m_j c_v):
///   dm_j/dt = sum(inflow) - sum(outflow)
///   dU_j/dt = c_p sum(inflow T_upstream) - c_p T_j sum(outflow) - P_j dV_j/dt
/// Each orifice flow is subtracted from one compartment and added to the other with the same
/// number, so total mass and energy (U + pressure work) are conserved to round-off.
///
/// advanceGas() integrates over one structural step [t, t + dt] by classic RK4 with the volume
/// linear across the step, V_j(t + s) = max(V_j + dV_j/dt s, V_min,j), sub-stepped when stiff:
/// each sub-step h <= substep_stiffness_factor / lambda_max (and <= max_substep_s if > 0), with
/// lambda the fastest relaxation rate of the network estimated at the start of the sub-step:
///   orifice:  k R_s (|d mdot/d P_u| T_u / V_u + |d mdot/d P_d| T_d / V_d)  (~ (d mdot/d m) of both sides)
///   volume:   (k - 1) |dV/dt| / V   (adiabatic compression)
/// A sub-step that would make a mass or an energy negative is retried at half the size.
///
/// Stiff steps (GasModel::implicit_above_substeps > 0 and dt lambda_max / substep_stiffness_factor
/// above it at the start of the step): backward Euler over the step instead, y = (m, U),
///   y1 = y0 + dt f(y1, V(t + dt), dV/dt),
/// solved by Newton with the Jacobian I - dt df/dy by finite differences of gasRates() (dense LU,
/// 2 x compartments unknowns), halving into 2, 4, .. 16 sub-steps if Newton fails or a mass or an
/// energy would turn negative (starting from the split that gas.max_substep_s asks for, if set),
/// and RK4 as the last resort. The flows at y1 move mass and energy
/// from one compartment to the other as in RK4, so mass and energy stay conserved to round-off;
/// first order in dt, but stable at any dt lambda: the fast modes it damps (the equalisation of a
/// folded compartment of 1e-4 of its volume, lambda up to 1e7 1/s) are in quasi-equilibrium
/// over a structural step (measured: thousands of RK4 sub-steps per structural step on the
/// antenna's first steps, against one backward-Euler step).

#include <vector>

#include <Eigen/Dense>

#include "inflatable_deployment/core/gas/gas_model.hpp"
#include "inflatable_deployment/core/state.hpp"

namespace inflatable_deployment {
namespace core {

/// Instantaneous flows of the network [kg/s].
struct GasFlows {
  std::vector<double> valve;              ///< into the valve's compartment (num_valves)
  std::vector<double> passage;            ///< from -> to (num_passages)
  std::vector<double> vent;               ///< out of the vent's compartment (num_vents)
  std::vector<double> compartment_in;     ///< total inflow (num_compartments)
  std::vector<double> compartment_out;    ///< total outflow (num_compartments)
  void resize(size_t compartments, size_t valves, size_t passages, size_t vents);
};

/// Scratch buffers of advanceGas(), sized on first use and reused (no allocation per step).
struct GasWorkspace {
  std::vector<double> mass, energy, stage_mass, stage_energy;  // (num_compartments)
  std::vector<double> volume, volume_rate;                     // at the stage time (num_compartments)
  std::vector<double> dmass[4], denergy[4];                    // RK4 stage rates
  GasFlows stage_flows[4];                                     // RK4 stage flows
  GasFlows step_flows;                                         // step-averaged flows
  // Backward Euler (sized 2 x num_compartments on first use)
  Eigen::VectorXd y0, y, f, f_perturbed, residual, delta;
  Eigen::MatrixXd jacobian;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  double jacobian_h = 0.0;      ///< sub-step the factorised I - h df/dy was formed with [s] (0: none)
  std::vector<int> color;       ///< distance-2 colouring of the compartments (passages as edges)
  int num_colors = 0;
  std::vector<std::vector<int>> neighbours;  ///< compartments joined to each by a passage
};

/// Diagnostics of one advanceGas() call.
struct GasStepReport {
  int substeps = 0;             ///< sub-steps taken (RK4 and backward Euler)
  int implicit_substeps = 0;    ///< of which backward Euler
  int newton_iterations = 0;    ///< Newton iterations of the backward-Euler sub-steps
  int halvings = 0;             ///< sub-steps retried at half size (positivity)
  double smallest_substep_s = 0.0;
  double fastest_rate_1_s = 0.0;  ///< largest lambda met [1/s]
};

/// Gas rates at (m, U) with volumes V and volume rates dV/dt (all num_compartments), using the
/// valve and passage settings of `state`; `flows` (if non-null, sized by the caller) receives
/// the instantaneous flows.
void gasRates(const GasModel& model, const State& state, const double* mass, const double* energy,
              const double* volume, const double* volume_rate, double* dmass, double* denergy, GasFlows* flows);

/// Advances m, U of `state` over dt_s (see file doc); uses state.compartment_volume (V(t)) and
/// compartment_volume_rate; writes the step-averaged flows (compartment_mass_flow_in/out,
/// valve_mass_flow, passage_mass_flow), gas_substeps, and P, T at the end of the step with the
/// extrapolated volume V + dV/dt dt (finish of the structural step replaces V by the measured
/// one and calls updateGasDerived()). Non-finite results leave the gas unchanged and pause the
/// run (state.pause) with a diagnostic.
GasStepReport advanceGas(const GasModel& model, State& state, double dt_s, GasWorkspace& workspace);

/// Fold deflection [rad] of a passage's hinge at positions x: the angle between the segment
/// axes (centroid ring_a -> ring, ring -> ring_b); 0 straight, pi folded back.
double passageHingeDeflection(const GasPassage& passage, const Positions& x);

/// Applies the passage opening law (GasPassage doc) at time t with the current pressures and
/// positions: latches on the pressure threshold, sets passage_open_fraction and records
/// passage_opened_at_s the first time a passage opens.
void updatePassages(const GasModel& model, const Positions& x, double time_s, State& state);

}  // namespace core
}  // namespace inflatable_deployment
