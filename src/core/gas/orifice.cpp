#include "inflatable_deployment/core/gas/orifice.hpp"

#include <cmath>

namespace inflatable_deployment {
namespace core {

double criticalPressureRatio(double k) { return std::pow(2.0 / (k + 1.0), k / (k - 1.0)); }

double chokedFlowFunction(double k) { return std::sqrt(k) * std::pow(2.0 / (k + 1.0), (k + 1.0) / (2.0 * (k - 1.0))); }

namespace {
// Subsonic branch at pressure ratio r (r_c <= r <= 1).
double subsonicFlow(double cda, double pu, double tu, double r, const GasProperties& gas) {
  const double k = gas.heat_capacity_ratio;
  const double bracket = std::pow(r, 2.0 / k) - std::pow(r, (k + 1.0) / k);
  if (bracket <= 0.0) return 0.0;
  return cda * pu * std::sqrt(2.0 * k / ((k - 1.0) * gas.gas_constant_j_kgk * tu) * bracket);
}
}  // namespace

double orificeMassFlow(double cda, double pu, double tu, double pd, const GasProperties& gas) {
  if (!(cda > 0.0) || !(pu > 0.0) || !(tu > 0.0) || pd >= pu) return 0.0;
  const double k = gas.heat_capacity_ratio;
  const double r = pd > 0.0 ? pd / pu : 0.0;
  // Choked: independent of the downstream pressure.
  if (r <= criticalPressureRatio(k)) {
    return cda * pu / std::sqrt(gas.gas_constant_j_kgk * tu) * chokedFlowFunction(k);
  }
  // Linear branch near equalisation, continuous with the subsonic branch at r_l.
  const double rl = gas.linear_branch_ratio;
  if (r > rl) return subsonicFlow(cda, pu, tu, rl, gas) * (1.0 - r) / (1.0 - rl);
  return subsonicFlow(cda, pu, tu, r, gas);
}

double signedOrificeMassFlow(double cda, double p1, double t1, double p2, double t2, const GasProperties& gas) {
  if (p1 >= p2) return orificeMassFlow(cda, p1, t1, p2, gas);
  return -orificeMassFlow(cda, p2, t2, p1, gas);
}

}  // namespace core
}  // namespace inflatable_deployment
