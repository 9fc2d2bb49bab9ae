#include "inflatable_deployment/core/implicit.hpp"

#include <algorithm>
#include <chrono>

#include "inflatable_deployment/core/errors.hpp"

namespace inflatable_deployment {
namespace core {

namespace {

/// Closed neighbourhoods (the node itself and every node it is coupled to), sorted.
std::vector<std::vector<int>> closedNeighbourhoods(int num_nodes, const std::vector<std::pair<int, int>>& pairs) {
  std::vector<std::vector<int>> out(static_cast<size_t>(num_nodes));
  for (int i = 0; i < num_nodes; ++i) out[static_cast<size_t>(i)].push_back(i);
  for (const auto& p : pairs) {
    if (p.first < 0 || p.second < 0 || p.first >= num_nodes || p.second >= num_nodes) {
      throw Error("implicit: coupling (" + std::to_string(p.first) + ", " + std::to_string(p.second) + ") names a node outside [0, " +
                  std::to_string(num_nodes) + ")");
    }
    if (p.first == p.second) continue;
    out[static_cast<size_t>(p.first)].push_back(p.second);
    out[static_cast<size_t>(p.second)].push_back(p.first);
  }
  for (auto& list : out) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  return out;
}

}  // namespace

std::vector<int> distanceTwoColouring(int num_nodes, const std::vector<std::pair<int, int>>& pairs) {
  const std::vector<std::vector<int>> neighbours = closedNeighbourhoods(num_nodes, pairs);
  std::vector<int> colour(static_cast<size_t>(num_nodes), -1);
  std::vector<int> seen_by;  // seen_by[c] == i: colour c is taken near node i
  for (int i = 0; i < num_nodes; ++i) {
    for (int k : neighbours[static_cast<size_t>(i)]) {
      for (int j : neighbours[static_cast<size_t>(k)]) {
        const int c = colour[static_cast<size_t>(j)];
        if (c < 0) continue;
        if (static_cast<int>(seen_by.size()) <= c) seen_by.resize(static_cast<size_t>(c) + 1, -1);
        seen_by[static_cast<size_t>(c)] = i;
      }
    }
    int c = 0;
    while (c < static_cast<int>(seen_by.size()) && seen_by[static_cast<size_t>(c)] == i) ++c;
    colour[static_cast<size_t>(i)] = c;
  }
  return colour;
}

ImplicitSystem::ImplicitSystem(const Eigen::VectorXd& mass, const Eigen::VectorXd& damping, const std::vector<char>& fixed,
                               const std::vector<std::pair<int, int>>& pairs, const std::vector<std::pair<int, int>>& differenced)
    : mass_(mass), damping_(damping), fixed_(fixed) {
  const int n = static_cast<int>(mass_.size());
  if (damping_.size() != n || static_cast<int>(fixed_.size()) != n) throw Error("ImplicitSystem: mass, damping and fixed sizes differ");
  std::vector<std::pair<int, int>> all = pairs;
  all.insert(all.end(), differenced.begin(), differenced.end());
  neighbours_ = closedNeighbourhoods(n, all);
  const std::vector<std::vector<int>> near = closedNeighbourhoods(n, differenced);
  differenced_.resize(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) {
    const std::vector<int>& rows = neighbours_[static_cast<size_t>(j)];
    const std::vector<int>& fd = near[static_cast<size_t>(j)];
    differenced_[static_cast<size_t>(j)].resize(rows.size());
    for (size_t k = 0; k < rows.size(); ++k) differenced_[static_cast<size_t>(j)][k] = std::binary_search(fd.begin(), fd.end(), rows[k]) ? 1 : 0;
  }
  colour_ = distanceTwoColouring(n, differenced);
  for (int c : colour_) num_colours_ = std::max(num_colours_, c + 1);
  colour_nodes_.assign(static_cast<size_t>(num_colours_), {});
  for (int i = 0; i < n; ++i) colour_nodes_[static_cast<size_t>(colour_[static_cast<size_t>(i)])].push_back(i);

  // Pattern: column 3 j + a holds rows 3 i + b for i in N[j] (sorted), b = 0, 1, 2.
  size_t nonzeros = 0;
  for (const auto& list : neighbours_) nonzeros += 9 * list.size();
  matrix_.resize(3 * n, 3 * n);
  matrix_.reserve(Eigen::VectorXi::Constant(3 * n, 0));
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(nonzeros);
  for (int j = 0; j < n; ++j) {
    for (int a = 0; a < 3; ++a) {
      for (int i : neighbours_[static_cast<size_t>(j)]) {
        for (int b = 0; b < 3; ++b) entries.emplace_back(3 * i + b, 3 * j + a, i == j && a == b ? 1.0 : 0.0);
      }
    }
  }
  matrix_.setFromTriplets(entries.begin(), entries.end());
  matrix_.makeCompressed();
  x_trial_.setZero(3, n);
  v_trial_.setZero(3, n);
  f_trial_.setZero(3, n);
  rhs_.setZero(3 * n);
  sol_.setZero(3 * n);
}

bool ImplicitSystem::formAndFactor(const Positions& x, const Velocities& v, const Forces& f0, double h, double perturbation_m,
                                   const ForceFunction& f, const StiffnessFunction& stiffness) {
  const int n = static_cast<int>(mass_.size());
  const double e = perturbation_m / h;  // the velocity perturbation [m/s]
  const int* outer = matrix_.outerIndexPtr();
  double* values = matrix_.valuePtr();
  x_trial_ = x;
  v_trial_ = v;
  for (int c = 0; c < num_colours_; ++c) {
    const std::vector<int>& nodes = colour_nodes_[static_cast<size_t>(c)];
    for (int a = 0; a < 3; ++a) {
      bool any = false;
      for (int j : nodes) {
        if (fixed_[static_cast<size_t>(j)]) continue;
        v_trial_(a, j) += e;
        x_trial_(a, j) += perturbation_m;
        any = true;
      }
      if (!any) continue;
      f_trial_.setZero();
      f(x_trial_, v_trial_, f_trial_);
      ++evaluations_;
      for (int j : nodes) {
        if (fixed_[static_cast<size_t>(j)]) continue;
        v_trial_(a, j) = v(a, j);
        x_trial_(a, j) = x(a, j);
        const int column = 3 * j + a;
        const std::vector<int>& rows = neighbours_[static_cast<size_t>(j)];
        const std::vector<char>& near = differenced_[static_cast<size_t>(j)];
        for (size_t k = 0; k < rows.size(); ++k) {
          const int i = rows[k];
          double* block = values + outer[column] + 3 * k;
          for (int b = 0; b < 3; ++b) {
            double value = 0.0;
            if (!fixed_[static_cast<size_t>(i)]) {
              if (near[k]) value = -h * (f_trial_(b, i) - f0(b, i)) / e;
              if (i == j && a == b) value += mass_[j] + h * damping_[j];
            }
            block[b] = value;
          }
        }
      }
    }
  }
  // Analytic blocks: + h^2 K_ij
  if (stiffness) {
    const double h2 = h * h;
    stiffness([&](int i, int j, const Mat3& k) {
      if (fixed_[static_cast<size_t>(i)] || fixed_[static_cast<size_t>(j)]) return;
      const std::vector<int>& rows = neighbours_[static_cast<size_t>(j)];
      const auto it = std::lower_bound(rows.begin(), rows.end(), i);
      if (it == rows.end() || *it != i) throw Error("ImplicitSystem: stiffness block (" + std::to_string(i) + ", " + std::to_string(j) + ") outside the couplings");
      const size_t pos = static_cast<size_t>(it - rows.begin());
      for (int a = 0; a < 3; ++a) {
        double* block = values + outer[3 * j + a] + 3 * pos;
        for (int b = 0; b < 3; ++b) block[b] += h2 * k(b, a);
      }
    });
  }
  // Fixed nodes: identity columns (their rows were set to zero above, the diagonal below).
  for (int j = 0; j < n; ++j) {
    if (!fixed_[static_cast<size_t>(j)]) continue;
    for (int a = 0; a < 3; ++a) {
      const int column = 3 * j + a;
      const std::vector<int>& rows = neighbours_[static_cast<size_t>(j)];
      for (size_t k = 0; k < rows.size(); ++k) {
        for (int b = 0; b < 3; ++b) values[outer[column] + 3 * k + b] = rows[k] == j && a == b ? 1.0 : 0.0;
      }
    }
  }
  const auto factor_start = std::chrono::steady_clock::now();
  if (!analysed_) {
    lu_.analyzePattern(matrix_);
    analysed_ = true;
  }
  lu_.factorize(matrix_);
  factor_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - factor_start).count();
  return lu_.info() == Eigen::Success;
}

void ImplicitSystem::solve(const Forces& rhs, Forces& out) {
  const int n = static_cast<int>(mass_.size());
  for (int i = 0; i < n; ++i) {
    for (int b = 0; b < 3; ++b) rhs_[3 * i + b] = fixed_[static_cast<size_t>(i)] ? 0.0 : rhs(b, i);
  }
  sol_ = lu_.solve(rhs_);
  out.resize(3, n);
  for (int i = 0; i < n; ++i) {
    for (int b = 0; b < 3; ++b) out(b, i) = fixed_[static_cast<size_t>(i)] ? 0.0 : sol_[3 * i + b];
  }
}

}  // namespace core
}  // namespace inflatable_deployment
