#pragma once
/// @file orifice.hpp
/// Isentropic orifice (nozzle) mass flow of an ideal gas (METHOD.md section 3).
///
/// Upstream u is the side of higher pressure, r = P_d / P_u, r_c = (2/(k+1))^(k/(k-1)):
/// - choked    (r <= r_c): mdot = Cd A P_u / sqrt(R_s T_u) * sqrt(k) (2/(k+1))^((k+1)/(2(k-1)))
/// - subsonic  (r_c < r <= r_l): mdot = Cd A P_u sqrt(2k / ((k-1) R_s T_u) (r^(2/k) - r^((k+1)/k)))
/// - linear    (r > r_l, r_l = 0.999 by default): mdot = mdot_subsonic(r_l) (1 - r) / (1 - r_l),
///   which meets the subsonic branch continuously at r_l and vanishes at r = 1 with a finite
///   slope (the subsonic branch has an infinite slope there, which makes the ODE stiff/rough).

namespace inflatable_deployment {
namespace core {

/// Default pressure ratio above which the linear (laminar) branch is used [-].
constexpr double kLinearBranchRatio = 0.999;

/// Critical (choking) pressure ratio r_c = (2/(k+1))^(k/(k-1)); 0.5283 for k = 1.4.
double criticalPressureRatio(double heat_capacity_ratio);

/// Dimensionless choked flow function sqrt(k) (2/(k+1))^((k+1)/(2(k-1))); 0.6847 for k = 1.4.
/// Choked mdot = Cd A P_u / sqrt(R_s T_u) times this.
double chokedFlowFunction(double heat_capacity_ratio);

/// Ideal-gas constants of the network.
struct GasProperties {
  double gas_constant_j_kgk = 296.798;   ///< R_s [J/(kg K)]
  double heat_capacity_ratio = 1.4;      ///< k [-]
  double linear_branch_ratio = kLinearBranchRatio;  ///< r_l [-], in (r_c, 1)
  double cv() const { return gas_constant_j_kgk / (heat_capacity_ratio - 1.0); }  ///< [J/(kg K)]
  double cp() const { return heat_capacity_ratio * cv(); }                         ///< [J/(kg K)]
};

/// Mass flow [kg/s] through an orifice of effective area Cd A [m^2] from upstream (P_u [Pa],
/// T_u [K]) to downstream P_d [Pa]. Returns 0 when P_d >= P_u or when P_u, T_u or the area is
/// not positive (flow only from higher to lower pressure; the caller picks the upstream side).
double orificeMassFlow(double effective_area_m2, double upstream_pressure_pa, double upstream_temperature_k,
                       double downstream_pressure_pa, const GasProperties& gas);

/// Signed flow [kg/s] from side 1 to side 2 (negative when side 2 has the higher pressure);
/// the upstream temperature is the one of the higher-pressure side.
double signedOrificeMassFlow(double effective_area_m2, double pressure_1_pa, double temperature_1_k,
                             double pressure_2_pa, double temperature_2_k, const GasProperties& gas);

}  // namespace core
}  // namespace inflatable_deployment
