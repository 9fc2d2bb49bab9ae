#pragma once
/// @file scenario.hpp
/// The scenario schema: one YAML file describes a whole run. These plain structs (in-class
/// defaults, SI units) are what the one loader (scenario_loader.hpp) produces, and what the node
/// and deploy_sim consume. Each struct has validate(key_prefix) that throws ConfigError naming
/// the key, the value and what was expected.
///
/// Top-level YAML layout (every key optional unless marked required):
/// @code{.yaml}
/// name: tube_validation                 # required, [a-z0-9_]
/// description: "..."
/// assembly: standalone                  # standalone | iae_antenna
/// materials:                            # required, at least one membrane material
///   kapton: {youngs_modulus_pa: 3.5e9, poisson_ratio: 0.35, thickness_m: 1.27e-4, density_kg_m3: 1450}
/// cable_material: {youngs_modulus_pa: 131e9, diameter_m: 1.2e-3, density_kg_m3: 1440}
/// members:                              # required, a list
///   - {name: tube, type: tube, material: kapton, length_m: 0.2, section_radius_m: 0.012,
///      rings: 21, nodes_per_ring: 12, refinement: 1,
///      fold: {pattern: fold_in_half, segments: 2, included_angle_deg: 40, flattened_arc_radius_m: 0.1}}
/// rigid_bodies: [{name: tip_column, member: tube, attach: tip_ring, mass_kg: 0.0757, radius_m: 0.005, height_m: 0.03}]
/// gas: {specific_gas_constant_j_kgk: 296.798, heat_capacity_ratio: 1.4, ambient_pressure_pa: 1030,
///       initial_pressure_pa: 1030, initial_temperature_k: 300.68, implicit_above_substeps: 16}
/// passages: [{name: fold, from: tube_0, to: tube_1, area_m2: 2e-5, ...}]
/// valves: [{name: inlet, compartment: tube_0, mode: supply, ...}]
/// valve_schedule: [{time_s: 0, valve: inlet, action: open, value: 1}]
/// membrane: {wrinkling: true, slack_residual_factor: 0.001}
/// hinges: {enabled: true}
/// damping: {mass_proportional_ratio: 0.02, stiffness_proportional_ratio: 0.0}
/// contact: {enabled: true, thickness_m: 0, stiffness_n_m: 0, damping_ratio: 0.1, edge_edge: false, collision_filter: true, impact_zones: true}
/// joints: {closing_time_s: 0}
/// gravity: {enabled: false, acceleration_m_s2: [0, 0, -9.81]}
/// integrator: {time_step_s: 0, safety_factor: 0.9, substep_if_unstable: false, duration_s: 0.5, threads: 0}
/// output: {frame_interval_s: 0.01, history_interval_s: 0.001, tracked_nodes: [tip], dxf_times_s: []}
/// @endcode

#include <array>
#include <map>
#include <string>
#include <vector>

namespace inflatable_deployment {
namespace core {

/// Isotropic membrane material. [Pa], [-], [m], [kg/m^3]
struct MembraneMaterial {
  std::string name;
  double youngs_modulus_pa = 3.5e9;   ///< E [Pa]
  double poisson_ratio = 0.35;        ///< nu [-], in (-1, 0.5)
  double thickness_m = 1.27e-4;       ///< t [m]
  double density_kg_m3 = 1450.0;      ///< rho [kg/m^3]
  void validate(const std::string& key) const;
};

/// Tension-only cable material (Kevlar by default).
struct CableMaterial {
  double youngs_modulus_pa = 131e9;   ///< E [Pa]
  double diameter_m = 1.2e-3;         ///< d [m], area pi d^2 / 4
  double density_kg_m3 = 1440.0;      ///< rho [kg/m^3]
  void validate(const std::string& key) const;
};

enum class MemberType { Tube, Torus, Lens };
enum class FoldPattern { None, ZFold, FoldInHalf, Zigzag, LensFold, LensPleat };

/// Fold pattern of one member (METHOD.md section 1). Fields unused by a pattern are ignored.
struct FoldParams {
  FoldPattern pattern = FoldPattern::None;
  int segments = 1;                     ///< tube: number of Z-fold segments k (fold_in_half: 2)
  double included_angle_deg = 180.0;    ///< tube fold_in_half: included angle between halves [deg]
  double zfold_tilt_deg = 0.0;          ///< tube z_fold: tilt of each segment from the member axis' fold plane normal [deg] (0: fully stacked)
  double flattened_arc_radius_m = 0.0;  ///< Eq 1: R2 > R1 [m]; 0 = default 4 R1
  /// tube: layer gap of a crease ring / R1 [-]; 0 = the default (FoldOptions: 0.25, antenna 0.1),
  /// capped at half the ring spacing and by the Eq 1 section's thickness
  double crease_gap_ratio = 0.0;
  int sides = 24;                       ///< torus / lens circumferential zigzag: polygon sides n
  double folded_axis_radius_m = 0.0;    ///< torus: folded axis circumradius r [m] (theta = acos(r/R))
  double fold_ratio = 0.5;              ///< lens: folded radial extent / unfolded [-] (lens_pleat: its upper bound)
  /// lens: canopy nested this far under the reflector [m] (lens_fold: along the mitred normal;
  /// lens_pleat: along the axis, which clears the reflector's faces by offset x
  /// FoldOptions::lens_pleat_min_normal_z)
  double canopy_offset_m = 1e-3;
  /// lens: folded height budget [m]; lens_fold scales its amplitudes down to fit it (the edges
  /// are shortened, slack, by 1 - scale at most); lens_pleat keeps every node within it.
  /// 0 = FoldOptions::lens_max_height_m (0.45 m).
  double max_height_m = 0.0;
  /// lens_pleat: smallest distance between non-adjacent reflector triangles of the folded lens [m]
  double layer_clearance_m = 0.003;
  void validate(const std::string& key, MemberType type) const;
};

/// One inflatable member: geometry, mesh resolution, material and fold.
struct MemberParams {
  std::string name;
  MemberType type = MemberType::Tube;
  std::string material;                 ///< a key of `materials`
  // tube
  double length_m = 0.0;                ///< tube length L1 [m]
  double section_radius_m = 0.0;        ///< tube R1 / torus r_s [m]
  // torus
  double axis_radius_m = 0.0;           ///< torus axis circle radius R [m]
  // lens
  double aperture_m = 0.0;              ///< lens aperture D [m]
  double focal_length_m = 0.0;          ///< lens focal length f [m]
  // mesh resolution at refinement 1
  int rings = 5;                        ///< tube: rings along the length; torus: sections; lens: rings per surface
  int nodes_per_ring = 6;               ///< nodes per ring / per torus section / per lens ring
  int refinement = 1;                   ///< >= 1; multiplies rings-1 (or sections) and nodes per ring
  FoldParams fold;
  // placement (standalone assembly): base centre and axis direction
  std::array<double, 3> base_position_m{{0.0, 0.0, 0.0}};
  std::array<double, 3> axis{{0.0, 0.0, 1.0}};
  bool fix_base = true;                 ///< tube: fix the base ring for the whole run
  void validate(const std::string& key) const;
};

/// A rigid body attached to a ring of a member (the validation tube's tip column).
struct RigidBodyParams {
  std::string name;
  std::string member;                   ///< member it is attached to
  std::string attach = "tip_ring";      ///< tip_ring | base_ring
  double mass_kg = 0.0;                 ///< [kg]
  double radius_m = 0.0;                ///< solid cylinder radius [m] (inertia)
  double height_m = 0.0;                ///< solid cylinder height [m] (inertia), centre height/2 beyond the ring
  void validate(const std::string& key) const;
};

/// Ideal gas and ambient (METHOD.md section 3).
struct GasParams {
  double specific_gas_constant_j_kgk = 296.798;  ///< R_s [J/(kg K)] (nitrogen)
  double heat_capacity_ratio = 1.4;              ///< k = c_p / c_v [-]
  double ambient_pressure_pa = 0.0;              ///< P_ambient [Pa] (0: vacuum)
  double initial_pressure_pa = 0.0;              ///< residual gas pressure in every compartment [Pa]
  double initial_temperature_k = 293.15;         ///< residual gas temperature [K]
  double minimum_volume_m3 = 0.0;                ///< clamp of V; 0 = 1e-4 x design volume per compartment
  double max_substep_s = 0.0;                    ///< RK4 sub-step cap [s]; 0 = automatic
  /// Stiff steps: when the RK4 stability rule asks for more than this many sub-steps in one
  /// structural step (small folded compartments, fast equalisation), the step is taken by backward
  /// Euler instead (gas_network.hpp); 0 = always RK4 [-].
  int implicit_above_substeps = 16;
  void validate(const std::string& key) const;
};

/// A passage between two compartments (an orifice that opens).
struct PassageParams {
  std::string name;
  std::string from;                          ///< compartment name
  std::string to;                            ///< compartment name
  double area_m2 = 0.0;                      ///< fully open area [m^2]; 0 = section area / 10
  double discharge_coefficient = 0.6;        ///< Cd [-]
  double open_pressure_difference_pa = -1;   ///< opens (and stays open) once |P_from - P_to| exceeds this [Pa]; < 0 disables
  std::string hinge;                         ///< hinge whose fold angle pinches the passage ("" none)
  double closed_deflection_deg = 180.0;      ///< area 0 at or above this hinge deflection [deg]
  double open_deflection_deg = 0.0;          ///< full area at or below this deflection [deg]; linear between
  bool initially_open = false;
  void validate(const std::string& key) const;
};

enum class ValveMode { Supply, MassFlow, Regulator };

/// An inflation valve feeding one compartment.
struct ValveParams {
  std::string name;
  std::string compartment;
  ValveMode mode = ValveMode::Supply;
  double supply_pressure_pa = 0.0;           ///< supply / regulator source pressure [Pa]
  double supply_temperature_k = 293.15;      ///< [K]
  double area_m2 = 0.0;                      ///< orifice area [m^2]
  double discharge_coefficient = 0.6;        ///< Cd [-]
  double mass_flow_kg_s = 0.0;               ///< mass_flow mode: imposed rate when fully open [kg/s]
  double target_pressure_pa = 0.0;           ///< regulator: absolute pressure held in the compartment [Pa]
  double initial_open_fraction = 0.0;        ///< [0, 1]
  /// Largest mass flow a scheduled or run-time set_mass_flow may impose [kg/s]; 0 = automatic:
  /// the choked flow of the valve's supply through Cd A (supply_pressure_pa and area_m2 > 0),
  /// else mass_flow_kg_s. A command above it is refused with a message naming the limit.
  double max_mass_flow_kg_s = 0.0;
  void validate(const std::string& key) const;
  /// The mass-flow limit in force [kg/s]: max_mass_flow_kg_s if > 0, else the automatic rule
  /// above (chokedSupplyFlow() if the valve has a supply, else mass_flow_kg_s).
  double massFlowLimit(const GasParams& gas) const;
  /// Choked flow of the supply at full opening, Cd A P_s / sqrt(R_s T_s) sqrt(k)
  /// (2/(k+1))^((k+1)/(2(k-1))) [kg/s]: the most the supply can deliver (0 without a supply).
  double chokedSupplyFlow(const GasParams& gas) const;
};

enum class ValveAction { Open, Close, SetFraction, SetMassFlow, SetTargetPressure };

/// One scheduled valve command.
struct ValveCommandParams {
  double time_s = 0.0;
  std::string valve;
  ValveAction action = ValveAction::Open;
  double value = 1.0;                        ///< fraction [-], mass flow [kg/s] or pressure [Pa]
  void validate(const std::string& key) const;
};

struct MembraneParams {
  bool wrinkling = true;                     ///< tension-field model on
  double slack_residual_factor = 1e-3;       ///< stress factor of a slack triangle [-]
  void validate(const std::string& key) const;
};

struct HingeParams {
  bool enabled = true;                       ///< Eq 11 restoring moments on
  double exponent_coefficient = 3.12;        ///< the 3.12 of Eq 11 [-]
  /// How +M / -M reach the nodes: "segment_com" (rigid rotation of each segment about its own
  /// centre of mass) or "hinge_ring" (about the fold ring, the reaction on the ring).
  std::string torque_distribution = "segment_com";
  void validate(const std::string& key) const;
};

struct DampingParams {
  double mass_proportional_ratio = 0.0;      ///< c_i = 2 ratio omega_ref m_i; see integrator doc [-]
  double reference_frequency_hz = 0.0;       ///< omega_ref / 2 pi; 0 = lowest estimate from the mesh
  double stiffness_proportional_ratio = 0.0; ///< beta [s]: edge damping tension beta K_e d(eps)/dt
  void validate(const std::string& key) const;
};

struct ContactParams {
  bool enabled = true;
  double thickness_m = 0.0;                  ///< h* [m]; 0 = derived from the folded mesh
  double stiffness_n_m = 0.0;                ///< k_contact [N/m]; 0 = derived: E t, raised per node to hold the valves' pressure at h*/2 within 0.15 m/dt^2 (contact_model.hpp); a given value is used for every node
  double damping_ratio = 0.0;                ///< contact damping as a fraction of critical [-]
  bool edge_edge = false;                    ///< edge-edge proximity (not in the published method)
  bool collision_filter = true;              ///< continuous collision filter of the update: no node passes through a triangle (collision_filter.hpp; not in the published method)
  /// The filter's fallback when impulses cannot separate a pair (a node squeezed between two
  /// layers): rigid impact zones (true; no crossing, but the zone's nodes move together, which
  /// can hold a crease shut) or none (false; the pair is left to the penalty and may cross).
  /// Antenna, first 2 s: with zones 0 crossings, 14.4 % energy balance, tube_1 at 5.1 m; without,
  /// 38 crossings, 10.0 %, tube_1 at 7.2 m (docs/VALIDATION.md 3).
  bool impact_zones = true;
  /// Memory the contact's spatial hashes and proximity lists may take [MB]. A rebuild that would
  /// need more (a mesh that has blown up, boxes over the whole domain) pauses the run with a
  /// diagnostic before it allocates. The antenna at paper resolution needs under 10 MB.
  double memory_budget_mb = 512.0;
  void validate(const std::string& key) const;
};

/// Joints (ties) and cables that the stowed layout leaves longer than their design length.
/// Their rest length starts at the folded length and is drawn in linearly to the design length
/// over closing_time_s (like lines payed in by the deployment mechanism), instead of snapping
/// them taut at t = 0 with an enormous force. 0 = design length from t = 0.
struct JointParams {
  double closing_time_s = 0.0;               ///< [s] stowed ties (and cables, unless take-up) drawn in over this time
  /// true: cables whose stowed length exceeds their design length take up their slack instead:
  /// rest length max(design, shortest end-to-end distance so far), so a cable never pulls its
  /// ends together and is taut once they part again (energy-neutral: the rest length changes
  /// only while the cable is slack; forces/cable.hpp). false: drawn in over closing_time_s like
  /// the ties (the mechanism's work is booked as external work).
  bool cables_take_up_slack = false;
  /// > 0 (and no take-up): the cables are paid out freely (rest length max(stowed, end-to-end
  /// distance): no tension) until this time, then reeled in linearly from the rest length reached
  /// (or the present distance, if shorter: the slack is taken up first) to the design length over
  /// closing_time_s, like a deployment mechanism that hoists the lens
  /// into the torus once the structure carrying it is up [s]. 0: drawn in from t = 0.
  double cables_reel_in_at_s = 0.0;
  /// > 0: the reel's tension limit per cable [N]: while reeling in, a cable pulled harder than
  /// this pays out (a slip clutch) instead of dragging a snagged load through the structure; it
  /// locks at its design length once reeled in. 0: no limit.
  double cables_reel_tension_n = 0.0;
  /// > 0 (with a tension limit): the limit holds until this time, then is lifted; the reel goes on
  /// from the lengths reached to the design length by the end of the reel time
  /// (cables_reel_in_at_s + closing_time_s), whatever the tension [s]. Like a winch hoisting
  /// gently, then tensioning: a hoist pulling harder than a tube's Euler load (about 46 N for
  /// the antenna's 8 m tubes, pi^2 E t pi r^3 / L^2) buckles it when the load snags; a reel that
  /// slips cannot draw the lens out against its own inflation. 0: the limit holds throughout.
  double cables_reel_tension_until_s = 0.0;
  /// > 0 (with a tension limit): the limit is also lifted, as above, once the cables' mean
  /// end-to-end length has come within this distance of their mean design length: once the
  /// hoisted load is near its place, a condition instead of a time (a load snagged on the way up
  /// keeps the limit, and the structure) [m]. 0: no such condition.
  double cables_reel_tension_lift_length_m = 0.0;
  /// > 0: every lens is held folded by tension-only cords from each rim node to the reflector's
  /// and the canopy's apex (at their stowed distance, of the cable material) until this time, when they are cut
  /// (their stored energy leaves the books as driven work) [s]. Like the restraint a stowed
  /// reflector is packed with: hoisted by its rim cables, an unrestrained folded lens is pulled
  /// open along them and caught on the tubes. 0: no restraint.
  double lens_restraint_release_s = 0.0;
  void validate(const std::string& key) const;
};

struct GravityParams {
  bool enabled = false;
  std::array<double, 3> acceleration_m_s2{{0.0, 0.0, -9.81}};
  void validate(const std::string& key) const;
};

struct IntegratorParams {
  double time_step_s = 0.0;                  ///< 0 = safety_factor x stable limit
  double safety_factor = 0.9;                ///< fraction of the stable limit used when automatic
  bool substep_if_unstable = false;          ///< a step above the limit is sub-stepped instead of refused
  double duration_s = 1.0;                   ///< simulated time of a run [s]
  int threads = 0;                           ///< 0 = automatic: 2 above 256 triangles, one per 20,000 beyond 40,000, at most all cores (simulator.hpp)
  double energy_blowup_factor = 1e3;         ///< pause when kinetic energy exceeds this x (work in + initial + 1 J)
  /// Runaway guard: the run pauses when a node moves faster than this in a step [m/s]; 0 =
  /// automatic: the fastest elastic wave speed of the model's membrane materials,
  /// sqrt(E / (rho (1 - nu^2))) (361 m/s for the validation tube's film, 1,660 m/s for Kapton). A
  /// node outrunning the waves that carry its loads means the mesh is being torn apart by the
  /// numerics. Checked on every step before any contact structure is sized by the new positions.
  double max_node_speed_m_s = 0.0;
  /// Runaway guard: pauses when the nodes' bounding box grows beyond this along any axis [m]; 0 =
  /// automatic: 10 x the largest side of the bounding boxes of the design shape and the folded start.
  double max_extent_m = 0.0;
  /// Initial relaxation (0 = none): before t = 0, at most this many steps with the valves shut
  /// and kinetic damping (every node stopped when the kinetic energy passes a peak), so that the
  /// stowed configuration settles to equilibrium instead of releasing its stored strain
  /// dynamically; the run then starts from the relaxed positions, at rest, with residual gas.
  int relaxation_steps = 0;
  /// Relaxation ends when a kinetic-energy peak is below this x the strain energy [-].
  double relaxation_tolerance = 1e-3;
  /// Kinetic damping's scope: "global" every node taken back one step and stopped at a peak of the
  /// whole model's kinetic energy; "member" each member's nodes stopped where they are at a peak of
  /// that member's own kinetic energy (one member's relaxation then does not depend on how another
  /// vibrates), ending when every member that moved has its last peak below the tolerance.
  std::string relaxation_scope = "global";
  /// Time integration (simulator.hpp, implicit.hpp): "explicit" central differences at the stable
  /// step; "implicit" backward Euler at implicit_time_step_s throughout; "auto" explicit, switching
  /// to backward Euler while the motion is quasi-static (kinetic energy below
  /// implicit_below_kinetic_ratio x the strain energy for implicit_dwell_steps explicit steps) and
  /// back at once when it exceeds 4 x that ratio.
  std::string scheme = "explicit";
  double implicit_time_step_s = 0.0;         ///< backward-Euler step [s]; 0 = 20 x the explicit step
  double implicit_below_kinetic_ratio = 0.01;  ///< "auto": implicit while E_kin < this x E_strain [-]
  int implicit_dwell_steps = 200;            ///< "auto": explicit steps below the ratio before switching [-]
  /// "auto": no switch to backward Euler before this time: the quiet steps are counted from it
  /// (a hold after a schedule's dynamic phases, whose lulls backward Euler would damp) [s]
  double implicit_after_s = 0.0;
  int implicit_newton_iterations = 8;        ///< Newton iterations per backward-Euler step, at most [-]
  double implicit_tolerance = 1e-6;          ///< Newton stops at |residual| <= this x |h f| [-]
  int implicit_jacobian_reuse = 20;          ///< a Jacobian is reused for at most this many steps (chord Newton) [-]
  /// Stable-step rule (integrator.hpp): "conservative" the closed-form bounds (membrane Courant
  /// number plus the bars' Gershgorin rows); "spectral" the largest eigenvalue of M^-1 K of the
  /// unstressed model by Lanczos iteration.
  std::string stable_step = "conservative";
  void validate(const std::string& key) const;
};

struct OutputParams {
  double frame_interval_s = 0.0;             ///< VTK frame interval [s]; 0 = duration / 100
  double history_interval_s = 0.0;           ///< CSV history interval [s]; 0 = duration / 1000
  std::vector<std::string> tracked_nodes;    ///< "tip", "<member>:<node>" or a node index
  std::vector<double> dxf_times_s;           ///< configurations written as .dxf at these times
  void validate(const std::string& key) const;
};

enum class AssemblyLayout { Standalone, IaeAntenna };

/// The whole run.
struct Scenario {
  std::string name;
  std::string description;
  AssemblyLayout assembly = AssemblyLayout::Standalone;
  std::map<std::string, MembraneMaterial> materials;
  CableMaterial cable_material;
  std::vector<MemberParams> members;
  std::vector<RigidBodyParams> rigid_bodies;
  GasParams gas;
  std::vector<PassageParams> passages;
  std::vector<ValveParams> valves;
  std::vector<ValveCommandParams> valve_schedule;
  MembraneParams membrane;
  HingeParams hinges;
  DampingParams damping;
  ContactParams contact;
  JointParams joints;
  GravityParams gravity;
  IntegratorParams integrator;
  OutputParams output;
  /// Checks every field and cross-references (materials, members, compartments, valves).
  void validate() const;
};

const char* toString(MemberType type);
const char* toString(FoldPattern pattern);
const char* toString(ValveMode mode);
const char* toString(ValveAction action);

}  // namespace core
}  // namespace inflatable_deployment
