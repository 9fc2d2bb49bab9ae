#include "inflatable_deployment/core/gas/orifice.hpp"

#include <cmath>
#include <limits>

namespace inflatable_deployment {
namespace core {

double criticalPressureRatio(double k) { return std::pow(2.0 / (k + 1.0), k / (k - 1.0)); }

double chokedFlowFunction(double k) { return std::sqrt(k) * std::pow(2.0 / (k + 1.0), (k + 1.0) / (2.0 * (k - 1.0))); }

namespace {
double subsonicBracket(double r, double k) { return std::pow(r, 2.0 / k) - std::pow(r, (k + 1.0) / k); }

// Subsonic branch at pressure ratio r (r_c <= r <= 1), from its bracket r^(2/k) - r^((k+1)/k).
double subsonicFlow(double cda, double pu, double tu, double bracket, const GasProperties& gas) {
  const double k = gas.heat_capacity_ratio;
  if (bracket <= 0.0) return 0.0;
  return cda * pu * std::sqrt(2.0 * k / ((k - 1.0) * gas.gas_constant_j_kgk * tu) * bracket);
}

// The constants of one gas (k, r_l), computed once: every orifice is evaluated at every step,
// and recomputing them was half of the flow's pow() calls (3 % of the antenna run, perf).
struct FlowConstants {
  double k = std::numeric_limits<double>::quiet_NaN();
  double linear_ratio = std::numeric_limits<double>::quiet_NaN();
  double critical_ratio = 0.0;
  double choked_function = 0.0;
  double linear_bracket = 0.0;  // subsonicBracket(r_l, k)
};

const FlowConstants& flowConstants(const GasProperties& gas) {
  thread_local FlowConstants c;
  if (!(c.k == gas.heat_capacity_ratio && c.linear_ratio == gas.linear_branch_ratio)) {
    c.k = gas.heat_capacity_ratio;
    c.linear_ratio = gas.linear_branch_ratio;
    c.critical_ratio = criticalPressureRatio(c.k);
    c.choked_function = chokedFlowFunction(c.k);
    c.linear_bracket = subsonicBracket(c.linear_ratio, c.k);
  }
  return c;
}
}  // namespace

double orificeMassFlow(double cda, double pu, double tu, double pd, const GasProperties& gas) {
  if (!(cda > 0.0) || !(pu > 0.0) || !(tu > 0.0) || pd >= pu) return 0.0;
  const FlowConstants& c = flowConstants(gas);
  const double r = pd > 0.0 ? pd / pu : 0.0;
  // Choked: independent of the downstream pressure.
  if (r <= c.critical_ratio) {
    return cda * pu / std::sqrt(gas.gas_constant_j_kgk * tu) * c.choked_function;
  }
  // Linear branch near equalisation, continuous with the subsonic branch at r_l.
  const double rl = gas.linear_branch_ratio;
  if (r > rl) return subsonicFlow(cda, pu, tu, c.linear_bracket, gas) * (1.0 - r) / (1.0 - rl);
  return subsonicFlow(cda, pu, tu, subsonicBracket(r, gas.heat_capacity_ratio), gas);
}

double signedOrificeMassFlow(double cda, double p1, double t1, double p2, double t2, const GasProperties& gas) {
  if (p1 >= p2) return orificeMassFlow(cda, p1, t1, p2, gas);
  return -orificeMassFlow(cda, p2, t2, p1, gas);
}

}  // namespace core
}  // namespace inflatable_deployment
