# Validation tube: Miyazaki and Uchiki's micro-gravity experiment (METHOD.md section 1.6).
# A tube of section radius 12 mm and length 200 mm folded in half (included angle 40 deg), bottom
# ring fixed, a rigid column on the tip; nitrogen enters the bottom compartment, the passage at the
# fold opens as the fold unpinches, both compartments reach the 31 kPa design pressure (gauge).
name: tube_validation
description: "Tube R1 = 12 mm, L = 200 mm folded in half (40 deg), tip column 75.7 g, N2 to 31 kPa"
assembly: standalone

materials:
  film:                               # the experiment's membrane
    youngs_modulus_pa: 1.08e8
    poisson_ratio: 0.3
    thickness_m: 104.0e-6
    density_kg_m3: 910.0

members:
  - name: tube
    type: tube
    material: film
    length_m: 0.200
    section_radius_m: 0.012
    rings: 21                         # 20 bands along the length (10 per half)
    nodes_per_ring: 12
    refinement: 1
    fold:
      pattern: fold_in_half
      segments: 2
      included_angle_deg: 40.0        # 140 deg deflection from straight
      flattened_arc_radius_m: 0.048   # Eq 1: R2 = 4 R1
    base_position_m: [0.0, 0.0, 0.0]
    axis: [0.0, 0.0, 1.0]
    fix_base: true

rigid_bodies:
  - {name: tip_column, member: tube, attach: tip_ring, mass_kg: 0.0757, radius_m: 0.005, height_m: 0.030}

gas:                                  # nitrogen
  specific_gas_constant_j_kgk: 296.798
  heat_capacity_ratio: 1.4
  ambient_pressure_pa: 1030.0
  initial_pressure_pa: 1030.0         # residual gas at ambient pressure
  initial_temperature_k: 300.68

passages:
  - name: fold_passage                # pinched shut by the fold, opens as the halves straighten
    from: tube_0
    to: tube_1
    area_m2: 4.5e-5                   # section area / 10
    discharge_coefficient: 0.6
    hinge: tube_hinge_0
    closed_deflection_deg: 120.0
    open_deflection_deg: 60.0

valves:
  - name: inlet                       # regulator holding 31 kPa gauge in the bottom compartment
    compartment: tube_0
    mode: regulator
    supply_pressure_pa: 200000.0
    supply_temperature_k: 300.68
    area_m2: 8.0e-7                   # about 1 mm diameter
    discharge_coefficient: 0.6
    target_pressure_pa: 32030.0       # 31 kPa gauge + 1.03 kPa ambient
    initial_open_fraction: 0.0

valve_schedule:
  - {time_s: 0.0, valve: inlet, action: open, value: 1.0}

membrane: {wrinkling: true, slack_residual_factor: 0.001}
hinges: {enabled: true, exponent_coefficient: 3.12, torque_distribution: hinge_ring}  # 107 vs 830 crossings in 0.3 s
damping:                              # light: the unfolding itself must not be damped out
  mass_proportional_ratio: 0.05         # zeta at the reference frequency (c_i = 2 zeta omega_ref m_i)
  reference_frequency_hz: 5.0           # about the unfolding rate of the halves
  stiffness_proportional_ratio: 2.0e-6  # beta [s]: damps membrane vibration (zeta = beta omega / 2)
contact: {enabled: true, thickness_m: 0.0, stiffness_n_m: 0.0, damping_ratio: 0.1, edge_edge: false}
gravity: {enabled: false}
integrator:
  time_step_s: 0.0                    # automatic: safety_factor x stable limit
  safety_factor: 0.9
  substep_if_unstable: false
  duration_s: 0.6
  threads: 0
output:
  frame_interval_s: 0.01
  history_interval_s: 0.0005
  tracked_nodes: [tip]
  dxf_times_s: [0.0, 0.6]
