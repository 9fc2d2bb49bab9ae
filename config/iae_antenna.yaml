# The inflatable antenna (like NASA's Inflatable Antenna Experiment, METHOD.md section 1.5).
# Three Z-folded tubes from a fixed base carry a zigzag-folded torus; the lens (reflector +
# canopy, one compartment) hangs inside the torus on 24 Kevlar cables. Paper resolution:
# 596 nodes, 1152 triangles. Tubes and torus are inflated first to 23.6 kPa (gauge), then the
# lens to 100 Pa. Passages between neighbouring compartments open as their fold straightens.
name: iae_antenna
description: "IAE-like antenna: D = 6 m, f = 7.5 m lens, 3 tubes of 8.05 m, torus 7.5 / 7.0 m"
assembly: iae_antenna

materials:
  kapton: {youngs_modulus_pa: 3.5e9, poisson_ratio: 0.35, thickness_m: 1.27e-4, density_kg_m3: 1450.0}
cable_material: {youngs_modulus_pa: 131.0e9, diameter_m: 1.2e-3, density_kg_m3: 1440.0}

members:
  - name: tube_1
    type: tube
    material: kapton
    length_m: 8.0498
    section_radius_m: 0.06
    rings: 5
    nodes_per_ring: 6
    refinement: 1
    fold: {pattern: z_fold, segments: 4, flattened_arc_radius_m: 0.24}
  - name: tube_2
    type: tube
    material: kapton
    length_m: 8.0498
    section_radius_m: 0.06
    rings: 5
    nodes_per_ring: 6
    refinement: 1
    fold: {pattern: z_fold, segments: 4, flattened_arc_radius_m: 0.24}
  - name: tube_3
    type: tube
    material: kapton
    length_m: 8.0498
    section_radius_m: 0.06
    rings: 5
    nodes_per_ring: 6
    refinement: 1
    fold: {pattern: z_fold, segments: 4, flattened_arc_radius_m: 0.24}
  - name: torus
    type: torus
    material: kapton
    axis_radius_m: 3.625              # outer diameter 7.5 m, inner 7.0 m
    section_radius_m: 0.125
    rings: 24                         # sections around the axis
    nodes_per_ring: 6
    refinement: 1
    fold: {pattern: zigzag, sides: 24, folded_axis_radius_m: 1.8, flattened_arc_radius_m: 0.5}
  - name: lens
    type: lens
    material: kapton
    aperture_m: 6.0
    focal_length_m: 7.5
    rings: 8                          # per surface, plus the apex; the rim is shared
    nodes_per_ring: 24
    refinement: 1
    # Fold ratio 0.35 (METHOD.md 1.5 gives 0.5): folded to 0.5 the lens (radius 1.5 m) lies where
    # the tubes' second segments swing through as they straighten (a point at radius r is swept
    # below 1.81 m + 2 (r - 1.0 m)); at 0.35 (1.05 m) it clears them. At 0.5 it was pushed 0.6 m
    # off the axis, caught, and tube_1 buckled (docs/VALIDATION.md 3).
    # lens_pleat: 12 radial pleats per ring nested in a meridional accordion, solved for the least
    # edge strain with no triangle stretched in any direction (max 16.2 %, RMS 10.6 %, all
    # shortening; lens_fold: 43.9 % / 39.8 %); the canopy is its translate 15 mm down the axis, so
    # the layers are 0.30 mm apart (h* 0.15 mm). It needs relaxation_scope: member (below).
    fold: {pattern: lens_pleat, fold_ratio: 0.35, sides: 24, canopy_offset_m: 0.015}

gas:
  specific_gas_constant_j_kgk: 296.798   # nitrogen
  heat_capacity_ratio: 1.4
  ambient_pressure_pa: 0.0                # orbit
  initial_pressure_pa: 10.0               # residual gas
  initial_temperature_k: 293.15

passages:
  - {name: tube_1_passage_0, from: tube_1_0, to: tube_1_1, hinge: tube_1_hinge_0, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_1_passage_1, from: tube_1_1, to: tube_1_2, hinge: tube_1_hinge_1, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_1_passage_2, from: tube_1_2, to: tube_1_3, hinge: tube_1_hinge_2, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_2_passage_0, from: tube_2_0, to: tube_2_1, hinge: tube_2_hinge_0, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_2_passage_1, from: tube_2_1, to: tube_2_2, hinge: tube_2_hinge_1, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_2_passage_2, from: tube_2_2, to: tube_2_3, hinge: tube_2_hinge_2, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_3_passage_0, from: tube_3_0, to: tube_3_1, hinge: tube_3_hinge_0, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_3_passage_1, from: tube_3_1, to: tube_3_2, hinge: tube_3_hinge_1, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: tube_3_passage_2, from: tube_3_2, to: tube_3_3, hinge: tube_3_hinge_2, closed_deflection_deg: 150.0, open_deflection_deg: 90.0, open_pressure_difference_pa: 2000.0}
  - {name: torus_passage_0, from: torus_23, to: torus_0, hinge: torus_hinge_0, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_1, from: torus_0, to: torus_1, hinge: torus_hinge_1, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_2, from: torus_1, to: torus_2, hinge: torus_hinge_2, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_3, from: torus_2, to: torus_3, hinge: torus_hinge_3, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_4, from: torus_3, to: torus_4, hinge: torus_hinge_4, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_5, from: torus_4, to: torus_5, hinge: torus_hinge_5, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_6, from: torus_5, to: torus_6, hinge: torus_hinge_6, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_7, from: torus_6, to: torus_7, hinge: torus_hinge_7, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_8, from: torus_7, to: torus_8, hinge: torus_hinge_8, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_9, from: torus_8, to: torus_9, hinge: torus_hinge_9, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_10, from: torus_9, to: torus_10, hinge: torus_hinge_10, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_11, from: torus_10, to: torus_11, hinge: torus_hinge_11, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_12, from: torus_11, to: torus_12, hinge: torus_hinge_12, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_13, from: torus_12, to: torus_13, hinge: torus_hinge_13, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_14, from: torus_13, to: torus_14, hinge: torus_hinge_14, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_15, from: torus_14, to: torus_15, hinge: torus_hinge_15, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_16, from: torus_15, to: torus_16, hinge: torus_hinge_16, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_17, from: torus_16, to: torus_17, hinge: torus_hinge_17, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_18, from: torus_17, to: torus_18, hinge: torus_hinge_18, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_19, from: torus_18, to: torus_19, hinge: torus_hinge_19, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_20, from: torus_19, to: torus_20, hinge: torus_hinge_20, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_21, from: torus_20, to: torus_21, hinge: torus_hinge_21, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_22, from: torus_21, to: torus_22, hinge: torus_hinge_22, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}
  - {name: torus_passage_23, from: torus_22, to: torus_23, hinge: torus_hinge_23, closed_deflection_deg: 150.0, open_deflection_deg: 30.0}

# The tube passages also open (and stay open) once 2 kPa press against the pinched crease: at
# paper resolution a middle segment is one flat band between two creases (0.14 L of 18.8 L
# stowed), and left unpressurised while the tube unfolds it collapsed flat and stayed collapsed.
# Inlets sized so the whole schedule fits the 10 s run: a tube (0.091 m^3, 4 compartments) reaches
# 23.6 kPa in about 4 s through 2e-5 m^2; the torus (1.12 m^3) in about 3.5 s through three of
# 6e-5 m^2; the lens (8.5 m^3 to 100 Pa, 10 g of N2) in about 2.5 s through 3e-4 m^2 from 7 s,
# once the tubes and the torus are up and the lens hoisted into the torus (joints below).
valves:
  - {name: tube_1_inlet, compartment: tube_1_0, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 2.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: tube_2_inlet, compartment: tube_2_0, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 2.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: tube_3_inlet, compartment: tube_3_0, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 2.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: torus_inlet_0, compartment: torus_0, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 6.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: torus_inlet_8, compartment: torus_8, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 6.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: torus_inlet_16, compartment: torus_16, mode: regulator, supply_pressure_pa: 200000.0, supply_temperature_k: 293.15, area_m2: 6.0e-5, discharge_coefficient: 0.6, target_pressure_pa: 23600.0}
  - {name: lens_inlet, compartment: lens, mode: regulator, supply_pressure_pa: 10000.0, supply_temperature_k: 293.15, area_m2: 3.0e-4, discharge_coefficient: 0.6, target_pressure_pa: 100.0}

valve_schedule:                       # tubes and torus first, then the lens
  - {time_s: 0.0, valve: tube_1_inlet, action: open}
  - {time_s: 0.0, valve: tube_2_inlet, action: open}
  - {time_s: 0.0, valve: tube_3_inlet, action: open}
  - {time_s: 0.0, valve: torus_inlet_0, action: open}
  - {time_s: 0.0, valve: torus_inlet_8, action: open}
  - {time_s: 0.0, valve: torus_inlet_16, action: open}
  - {time_s: 7.0, valve: lens_inlet, action: open}

# Slack residual 1e-5 (not the default 1e-3): chosen for the lens_fold start, whose lens was drawn
# in to half its size; at 1e-3 the residual stiffness of its slack, strongly compressed triangles
# stored 4.6 kJ (SVK energy of Green strains near -0.375), released in the first milliseconds
# (lens nodes at 28 m/s). Kept with lens_pleat: the ensemble of docs/VALIDATION.md ran with it.
membrane: {wrinkling: true, slack_residual_factor: 1.0e-5}
hinges: {enabled: true, exponent_coefficient: 3.12}
# Mass-proportional damping 0.5 % at 1 Hz (was 5 %): in orbit it is a drag on rigid motion, and
# at 5 % hoisting the 10 kg lens buckled a deployed tube.
damping: {mass_proportional_ratio: 0.005, reference_frequency_hz: 1.0, stiffness_proportional_ratio: 2.0e-6}
contact: {enabled: true, thickness_m: 0.0, stiffness_n_m: 0.0, damping_ratio: 0.1, edge_edge: false}
# The stowed lens sits on top of the folded tubes, the torus at the bottom: its 24 cables are
# paid out freely while the tubes and the torus deploy (0-3.5 s), then reeled in to their design
# length over 3 s, hoisting the lens up the axis into the torus (the reel's work is booked).
# Drawn in from t = 0, or taking up slack, they held the torus down and no tube deployed. The
# lens is held folded during the hoist by restraint cords from its rim to its two apexes, cut at
# 5.0 s when it reaches the torus plane: hoisted by its rim, an unrestrained folded lens was
# pulled open along the cables and caught on the tubes (the tripod's lines cross the cables' path
# 3.8 m up), and a reel strong enough to place it then dragged it through them and buckled a tube
# in 2 of 3 runs (docs/VALIDATION.md 3). Restrained, the lens comes up the axis and the reel
# needs no tension limit (cables_reel_tension_n: 0).
joints: {closing_time_s: 3.0, cables_take_up_slack: false, cables_reel_in_at_s: 3.5, cables_reel_tension_n: 0.0, lens_restraint_release_s: 5.0}
gravity: {enabled: false}
# The stowed fold stores 561 J of strain energy (tube bands sheared by their crease gap): it is
# relaxed by kinetic damping before t = 0 with the valves shut (85 steps, 13.5 J left), instead
# of being released as a 25 m/s collapse of the crease rings (docs/VALIDATION.md 3). Each
# member's nodes are stopped at their own kinetic-energy peaks (relaxation_scope: member): with
# the pleated lens under the global scope, session 10's tubes stalled as inverted Vs.
integrator: {time_step_s: 0.0, safety_factor: 0.9, substep_if_unstable: false, duration_s: 10.0, threads: 0, relaxation_steps: 20000, relaxation_scope: member}
output:
  frame_interval_s: 0.05
  history_interval_s: 0.005
  tracked_nodes: [tip]                # the tube-top rings: the tube-torus joints (joint velocities)
  dxf_times_s: [0.0]
