#pragma once
/// @file implicit.hpp
/// The linear algebra of a backward-Euler step (integrator.scheme "implicit" or "auto"; the
/// Simulator runs the Newton iteration, simulator.hpp).
///
/// Backward Euler in velocity form, over one step h from (x_n, v_n):
///   v+ = v_n + dv,  x+ = x_n + h v+,
///   R(dv) = M dv - h (f(x+, v+) - C v+) = 0,
/// with M the lumped masses, C the mass-proportional damping (Eq 19) and f every force. Newton:
///   A ddv = -R,  A = M + h C - h J,  J = h df/dx + df/dv,
/// where J is the derivative of f(x_n + h (v_n + dv), v_n + dv) with respect to dv: one forward
/// difference in the velocity perturbs x by h e and v by e together, so that one evaluation per
/// column gives both the stiffness and the damping Jacobian.
///
/// Columns by colouring (Curtis, Powell and Reid, "On the estimation of sparse Jacobian
/// matrices", 1974): two nodes get the same colour only if no node is coupled to both
/// (a distance-2 colouring of the coupling graph, greedy in node order), so that one evaluation
/// with every node of a colour perturbed along one axis yields those nodes' columns at once:
/// 3 x colours evaluations per Jacobian (a triangle mesh: about 20 colours) instead of 3 x nodes.
/// The differenced couplings are the corners of each triangle and whatever the terms add
/// (ForceTerm::implicitCouplings()); a force that depends on other nodes corrupts the Jacobian
/// but not the solution, which is the residual's (a slower Newton iteration). Bars (cables,
/// restraints, ties) give their stiffness blocks analytically (ForceTerm::implicitStiffness()):
/// differenced, the 48 restraint cords of the antenna's lens (every rim node to each apex) and
/// the ties would take the colours from 27 to 50.
///
/// The matrix has the sparsity of the couplings (3 x 3 blocks), fixed over the run: the sparse
/// LU (Eigen::SparseLU, COLAMD ordering) analyses it once and refactorises each Jacobian.
/// Fixed nodes have identity rows and columns (dv = 0).

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <functional>
#include <utility>
#include <vector>

#include "inflatable_deployment/core/types.hpp"

namespace inflatable_deployment {
namespace core {

/// Greedy distance-2 colouring of the graph of `num_nodes` nodes and the undirected `pairs`:
/// colour[i] differs from the colour of every node within two edges of i. Returns the colours
/// (num_nodes), each in [0, number of colours).
std::vector<int> distanceTwoColouring(int num_nodes, const std::vector<std::pair<int, int>>& pairs);

class ImplicitSystem {
 public:
  /// The force f(x, v) [N] of the step's implicit terms into `force` (zeroed by the caller).
  using ForceFunction = std::function<void(const Positions& x, const Velocities& v, Forces& force)>;
  /// Block adder: add(i, j, K) adds the stiffness block K = -df_i/dx_j [N/m].
  using BlockAdder = std::function<void(int, int, const Mat3&)>;
  /// The analytic stiffness of the step's terms: calls add() for each block (may be empty).
  using StiffnessFunction = std::function<void(const BlockAdder& add)>;

  /// mass [kg], damping c_i [kg/s], fixed flags (num_nodes); `pairs`: every coupling (each pair
  /// once or more, either order; self-pairs ignored); `differenced`: the couplings of the
  /// differenced force (a subset of `pairs`; they set the colours).
  ImplicitSystem(const Eigen::VectorXd& mass, const Eigen::VectorXd& damping, const std::vector<char>& fixed,
                 const std::vector<std::pair<int, int>>& pairs, const std::vector<std::pair<int, int>>& differenced);

  int numColours() const { return num_colours_; }
  const std::vector<int>& colours() const { return colour_; }
  int numUnknowns() const { return static_cast<int>(mass_.size()) * 3; }

  /// Forms A = M + h C - h J at (x, v) by coloured forward differences of `f` (f0: its value
  /// there) and factorises it. `perturbation_m` is the position change h e of one column [m].
  /// Returns false if the factorisation failed (a singular matrix).
  /// `stiffness` adds the analytic blocks K (entering as + h^2 K).
  bool formAndFactor(const Positions& x, const Velocities& v, const Forces& f0, double h, double perturbation_m,
                     const ForceFunction& f, const StiffnessFunction& stiffness = StiffnessFunction());
  /// Solves A out = rhs (3 x num_nodes each) with the last factorisation (fixed nodes: out = 0).
  void solve(const Forces& rhs, Forces& out);

  /// The assembled matrix of the last formAndFactor() (tests).
  const Eigen::SparseMatrix<double>& matrix() const { return matrix_; }
  /// Force evaluations the Jacobians took so far.
  long long evaluations() const { return evaluations_; }
  /// Wall time spent in the LU factorisations so far [s].
  double factorSeconds() const { return factor_seconds_; }

 private:
  Eigen::VectorXd mass_, damping_;
  std::vector<char> fixed_;
  std::vector<std::vector<int>> neighbours_;  ///< closed neighbourhoods of all couplings, sorted (num_nodes)
  std::vector<std::vector<char>> differenced_;  ///< per neighbour: coupled in the differenced force
  std::vector<int> colour_;
  std::vector<std::vector<int>> colour_nodes_;
  int num_colours_ = 0;
  Eigen::SparseMatrix<double> matrix_;        ///< 3n x 3n, column-major, pattern fixed
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  bool analysed_ = false;
  Positions x_trial_;
  Velocities v_trial_;
  Forces f_trial_;
  Eigen::VectorXd rhs_, sol_;
  long long evaluations_ = 0;
  double factor_seconds_ = 0.0;
};

}  // namespace core
}  // namespace inflatable_deployment
