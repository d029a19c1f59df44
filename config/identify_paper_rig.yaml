# Identification of paper_rig (issue 9): `make identify` / `python -m rotor_rig_sim.tools.identify`.
#
# The paper (Nonlinear Dynamics 2016) gives b3 (0.1/0.2/0.3 mm) and Kc (7e6/9e6/1.1e7 N/m); its
# Table 1 with everything else is not available. The parameters below are searched, each within
# the physical range stated next to it; values not listed here come from `rig`. A parameter with
# low == high is held there. Bounds are checked on loading (each must make a valid rig).
# The search starts from the hand-tuned rig (its population holds it); its result is
# config/paper_rig.yaml.
rig: paper_rig_handtuned.yaml
seed: 9
parameters:
  mass_journal_a:
    path: stations.mass_kg[0]
    low: 2.0
    high: 20.0
    unit: kg
    why: lumped shaft mass at bearing 1 (a 40-80 mm steel shaft, 0.1-0.4 m of it)
  mass_disk_1:
    path: stations.mass_kg[1]
    low: 5.0
    high: 60.0
    unit: kg
    why: steel disk 1, 200-400 mm diameter, 20-60 mm thick
  mass_disk_2:
    path: stations.mass_kg[2]
    low: 2.0
    high: 40.0
    unit: kg
    why: steel disk 2 (the rubbing, unbalanced one); m2 != m3 is the paper's asymmetry
  mass_journal_d:
    path: stations.mass_kg[3]
    low: 2.0
    high: 20.0
    unit: kg
    why: lumped shaft mass at bearing 2
  stiffness_k1:
    path: shaft.stiffness_n_per_m[0]
    low: 1.0e6
    high: 3.0e7
    unit: N/m
    why: 3EI/l1^3 of a 30-70 mm steel shaft over 0.2-0.5 m (paper Eq. 6)
  stiffness_k2:
    path: shaft.stiffness_n_per_m[1]
    low: 1.0e6
    high: 3.0e7
    unit: N/m
    why: 12EI/l2^3 between the disks
  stiffness_k3:
    path: shaft.stiffness_n_per_m[2]
    low: 1.0e6
    high: 3.0e7
    unit: N/m
    why: 3EI/l3^3
  damping_journals:
    path: ["stations.damping_n_s_per_m[0]", "stations.damping_n_s_per_m[3]"]
    low: 50.0
    high: 3000.0
    unit: N s/m
    why: structural and support damping at the journals, small against the oil film's
  damping_disks:
    path: ["stations.damping_n_s_per_m[1]", "stations.damping_n_s_per_m[2]"]
    low: 50.0
    high: 3000.0
    unit: N s/m
    why: structural (shaft hysteresis, windage) damping at the disks; a few % of critical
  bearing_radius:
    path: bearing.radius_m
    low: 0.015
    high: 0.06
    unit: m
    why: journal radius R, 30-120 mm journals
  bearing_l_over_d:
    path: bearing.length_over_diameter
    low: 0.2
    high: 0.5
    unit: ""
    why: L/D; 0.5 is the limit of short-bearing theory (the model's film force)
  bearing_clearance:
    path: bearing.clearance_m
    low: 0.08e-3
    high: 0.4e-3
    unit: m
    why: radial clearance C; C/R 1-5 per mille is usual (0.08-0.4 mm over these radii)
  viscosity:
    path: bearing.viscosity_pa_s
    low: 0.005
    high: 0.1
    unit: Pa s
    why: ISO VG 10 hot (about 5 mPa s) to VG 100 at 40 degC (about 90 mPa s)
  stator_clearance:
    path: rub.clearance_m.disk_c
    low: 0.05e-3
    high: 0.6e-3
    unit: m
    why: rotor-stator gap delta at disk 2, from the bearing centre line
  friction:
    path: rub.friction
    low: 0.05
    high: 0.3
    unit: ""
    why: Coulomb friction of a lubricated to dry steel-on-steel (or brass) rub
  unbalance_phase:
    path: unbalance.phase_deg.disk_c
    low: 0.0
    high: 0.0
    unit: deg
    why: held at 0 - with disk 1 balanced (b2 = 0) the phase of b3 only shifts the time origin
stages:
  # Coarse: the full bounds, short runs (RK4 at 128 steps/rev, 100 revolutions of transient,
  # 48 kept: enough for P1..P16 and quasi-periodic curves), 32 speeds for the base case
  # (dense over 350-900 rad/s, where the paper's bands are) and 14 for each trend case.
  - name: coarse
    maxiter: 14
    popsize: 2
    steps_per_rev: 128
    transient: 100
    keep: 48
    speeds: [[100, 340, 4], [360, 900, 19], [950, 1600, 9]]
    trend_speeds: [[100, 400, 2], [450, 1000, 6], [1100, 1600, 6]]
  # Fine: ±15 % of each range around the coarse best, the paper's 256 steps/rev, longer runs.
  - name: fine
    maxiter: 11
    popsize: 2
    shrink: 0.15
    steps_per_rev: 256
    transient: 200
    keep: 64
    speeds: [[100, 340, 5], [355, 900, 28], [940, 1600, 12]]
    trend_speeds: [[100, 400, 3], [440, 1000, 9], [1050, 1600, 8]]
  # Final: ±5 % around the fine best at the paper report's run lengths (400 + 160
  # revolutions, `make paper`), on a grid that holds its 1400 rad/s point (S6). The fine
  # stage's shorter runs read some threshold and beat points otherwise than `make paper`
  # does: its best scored 10 agree / 1 partly / 1 disagree there and 7 / 3 / 2 in the report.
  - name: final
    maxiter: 2
    popsize: 2
    shrink: 0.05
    steps_per_rev: 256
    transient: 400
    keep: 160
    speeds: [[100, 340, 5], [355, 900, 28], [950, 1600, 14]]
    trend_speeds: [[100, 400, 3], [440, 1000, 9], [1050, 1600, 12]]
  # Report: not a search. The final stage's 6 best are run at `make paper`'s own settings
  # (301 speeds per case) and judged by its verdicts; the one with most "agree", then fewest
  # "disagree", then the lowest objective, is the result. On the final stage's 50 rad/s grid
  # a threshold near a verdict's limit reads on either side of it (the final best: 9 agree
  # there, 8 in the report; the fourth best: 9 in the report).
  - name: report
    select: 6
    steps_per_rev: 256
    transient: 400
    keep: 160
    speeds: [[100, 1600, 301]]
