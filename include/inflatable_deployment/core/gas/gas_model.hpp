#pragma once
/// @file gas_model.hpp
/// The compiled gas network (METHOD.md section 3): compartments with their closed surfaces
/// (membrane triangles + signed virtual caps), inter-compartment passages, inflation valves,
/// vents, the time-sorted valve schedule, and the ideal-gas constants. Immutable during a run;
/// the mutable gas state lives in State (compartment_*, valve_*, passage_* arrays).
///
/// Built once by buildGasModel() from the Scenario (gas, passages, valves, valve_schedule) and
/// the Assembly (compartments, caps, hinges). Names are resolved to indices here; an unknown
/// name throws ConfigError naming the key, e.g. "passages[0].from".

#include <Eigen/Geometry>  // cross products
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/assembly.hpp"
#include "inflatable_deployment/core/gas/orifice.hpp"
#include "inflatable_deployment/core/scenario.hpp"

#include "inflatable_deployment/core/state.hpp"
#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// A virtual cap as seen from one compartment: fan (centroid, ring[i], ring[i+1 mod n]) whose
/// right-hand normal points out of the compartment if sign = +1, into it if sign = -1.
struct SignedCap {
  IndexList ring;   ///< ordered ring nodes (global)
  int sign = 1;     ///< +1 / -1
  int cap = -1;     ///< index into Assembly::caps (-1 for hand-made models)
};

/// One gas compartment: its closed, outward-oriented surface and its volume clamp.
struct GasCompartment {
  std::string name;
  Triangles triangles;              ///< membrane triangles, outward CCW (node indices) 3 x n
  std::vector<SignedCap> caps;      ///< virtual caps closing the surface
  double design_volume_m3 = 0.0;    ///< unstressed volume [m^3]
  double minimum_volume_m3 = 0.0;   ///< clamp of V [m^3] (> 0)
};

/// An inter-compartment passage: an orifice of area open_fraction x area between `from` and `to`.
/// Opening law (open fraction, see updatePassages()):
///   fraction = max(latched ? 1 : 0, hinge fraction), latched once |P_from - P_to| exceeds
///   open_pressure_difference_pa (if >= 0) or from t = 0 if initially_open; the hinge fraction
///   is 0 at or above closed_deflection, 1 at or below open_deflection, linear between. A passage
///   with none of the three rules is always open.
struct GasPassage {
  std::string name;
  int from = -1;                          ///< compartment index
  int to = -1;                            ///< compartment index
  double area_m2 = 0.0;                   ///< fully open area [m^2] (> 0)
  double discharge_coefficient = 0.6;     ///< Cd [-]
  double open_pressure_difference_pa = -1.0;  ///< latch threshold [Pa]; < 0 disables
  bool initially_open = false;
  int hinge = -1;                         ///< assembly hinge index, -1 none
  IndexList hinge_ring;                   ///< the hinge's fold-line ring (copied from the Assembly)
  IndexList hinge_ring_a;                 ///< far-end ring of segment a
  IndexList hinge_ring_b;                 ///< far-end ring of segment b
  double closed_deflection_rad = kPi;     ///< area 0 at or above this deflection [rad]
  double open_deflection_rad = 0.0;       ///< full area at or below this deflection [rad]
};

/// An inflation valve feeding one compartment (ValveParams, resolved).
/// Flow into the compartment, at temperature supply_temperature_k (all modes are check valves:
/// never out of the compartment):
/// - Supply:    fraction x orifice(Cd A, P_supply, T_supply -> P_j)
/// - MassFlow:  fraction x mass_flow_setpoint
/// - Regulator: fraction x orifice(Cd A, P_supply, T_supply -> P_j) x s((P_target - P_j) / band),
///   s the smoothstep x^2 (3 - 2x) clamped to [0, 1], band = regulator_band_fraction x P_target:
///   full flow below P_target - band, smoothly throttled to zero at P_target, and the orifice
///   itself stops at P_supply, so P_j never exceeds min(P_target, P_supply).
struct GasValve {
  std::string name;
  int compartment = -1;
  ValveMode mode = ValveMode::Supply;
  double supply_pressure_pa = 0.0;        ///< [Pa]
  double supply_temperature_k = 293.15;   ///< [K]
  double area_m2 = 0.0;                   ///< [m^2]
  double discharge_coefficient = 0.6;     ///< Cd [-]
  double mass_flow_kg_s = 0.0;            ///< initial setpoint of MassFlow mode [kg/s]
  double target_pressure_pa = 0.0;        ///< initial regulator target [Pa]
  double initial_open_fraction = 0.0;     ///< [0, 1]
  /// Largest mass-flow setpoint a command may set [kg/s]: buildGasModel() sets
  /// ValveParams::massFlowLimit(); unlimited in a model built by hand.
  double max_mass_flow_kg_s = std::numeric_limits<double>::infinity();
};

/// A vent: an orifice between a compartment and the ambient (both directions; inflow at the
/// ambient temperature). Not a scenario key yet: added programmatically (tests, leak studies).
struct GasVent {
  std::string name;
  int compartment = -1;
  double area_m2 = 0.0;                   ///< [m^2]
  double discharge_coefficient = 0.6;     ///< Cd [-]
};

struct GasModel {
  GasProperties gas;                      ///< R_s, k, linear branch ratio
  double cv = 0.0;                        ///< c_v = R_s / (k - 1) [J/(kg K)]
  double cp = 0.0;                        ///< c_p = k c_v [J/(kg K)]
  double ambient_pressure_pa = 0.0;       ///< [Pa]
  double ambient_temperature_k = 293.15;  ///< temperature of gas entering through vents [K]
  double initial_pressure_pa = 0.0;       ///< residual gas [Pa]
  double initial_temperature_k = 293.15;  ///< residual gas [K]
  double max_substep_s = 0.0;             ///< RK4 sub-step cap [s]; 0 = only the stiffness rule
  double substep_stiffness_factor = 1.0;  ///< sub-step h <= factor / lambda_max (lambda: fastest rate) [-];
                                          ///< classic RK4 is stable to h lambda = 2.78 on a real eigenvalue
  int max_substeps = 100000;              ///< hard cap of sub-steps per structural step
  int implicit_above_substeps = 16;       ///< backward Euler when RK4 would need more sub-steps (0 = never)
  double regulator_band_fraction = 0.01;  ///< regulator throttling band / target [-]
  std::vector<GasCompartment> compartments;
  std::vector<GasPassage> passages;
  std::vector<GasValve> valves;
  std::vector<GasVent> vents;
  std::vector<ValveCommandParams> schedule;  ///< valve_schedule, validated, stable-sorted by time

  int numCompartments() const { return static_cast<int>(compartments.size()); }
  int numPassages() const { return static_cast<int>(passages.size()); }
  int numValves() const { return static_cast<int>(valves.size()); }
  /// Index of the valve / compartment with that name, or -1.
  int valveIndex(const std::string& name) const;
  int compartmentIndex(const std::string& name) const;
};

/// Compiles the gas network. Minimum volumes: GasParams::minimum_volume_m3 if > 0, otherwise
/// 1e-4 x design volume (the Assembly's design_volume_m3, or the volume of the unstressed mesh
/// when that is 0). Passage area 0 -> section area / 10 of `from`. Throws ConfigError naming the
/// key for an unknown compartment, hinge or valve name, or an unusable value.
GasModel buildGasModel(const Scenario& scenario, const Assembly& assembly);

/// Signed volume [m^3] of compartment j at positions x (3 x num_nodes) by the divergence
/// theorem, V = 1/6 sum x1 . (x2 x x3) over its triangles and signed cap fans (not clamped).
double compartmentVolume(const GasCompartment& compartment, const Positions& x);

/// Clamped volumes max(V_j, V_min,j) of every compartment into `volumes` (resized).
void computeVolumes(const GasModel& model, const Positions& x, std::vector<double>& volumes);

/// Adds scale x dV_j/dx_i to out.col(i) for every node i of compartment j (triangles: A n / 3 to
/// each corner; caps: fan triangles likewise, the centroid's share spread equally over the ring).
/// Exact gradient of compartmentVolume() (the surface must be closed).
void addVolumeGradient(const GasCompartment& compartment, const Positions& x, double scale, Forces& out);

/// Sizes and fills the gas arrays of `state`: volumes from x (clamped), dV/dt = 0, residual gas
/// at initial_pressure_pa / initial_temperature_k (m = P V / (R_s T), U = P V / (k - 1)), valve
/// settings from their parameters, passages closed unless initially open (or rule-free),
/// flows 0, schedule cursor 0.
void initializeGasState(const GasModel& model, const Positions& x, State& state);

/// P_j = (k - 1) U_j / V_j and T_j = U_j / (m_j c_v) (T = initial temperature when m_j = 0)
/// from the state's mass, energy and volume; also energy.gas_internal = sum U_j.
void updateGasDerived(const GasModel& model, State& state);

}  // namespace core
}  // namespace inflatable_deployment
