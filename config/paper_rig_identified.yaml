# paper_rig as the issue-9 identification left it, at a reduced budget — NOT the shipped
# paper_rig.yaml. It matches more of the paper's statements (objective 0.495 -> 0.290; a full
# `make paper` with it: 6 agree / 3 partly / 3 disagree against 4/4/4) but loses the whip
# lock near f0 (S5, and the whip trends S9/S11 with it) that paper_rig.yaml reproduces, and
# its P2 band is whirl locked at 1/2X, not rub; so paper_rig.yaml stays the shipped rig and
# this file is the identification's result to compare against (docs/identification.md):
#     .venv/bin/bifurcation paper_rig_identified.yaml --from 100 --to 1600 --points 300
#
# b3 (0.1/0.2/0.3 mm) and Kc (7e6/9e6/1.1e7 N/m) are the paper's; the values marked
# "identified" come from the parameter identification of issue 9
# (`make identify`, config/identify_paper_rig.yaml: seeded differential evolution over the
# physical bounds quoted with each value, scored against the paper's statements S1-S12; see
# docs/identification.md for the budget, the objective breakdown and the bands reached).
# Objective 0.495 for the rig before (tuned by hand with the linear analysis), 0.290 now.
# Run `.venv/bin/python -m rotor_rig_sim.core.linear config/paper_rig_identified.yaml` for its modes.
name: paper_rig_identified
description: >-
  Asymmetric double-disk rotor on two short oil-film bearings, at the scale of the
  paper's simulations (Nonlinear Dynamics 2016); parameters identified against its statements.
stations:
  # A: bearing-1 journal, B: disk 1, C: disk 2, D: bearing-2 journal (m2 != m3: the paper's
  # asymmetry).
  # mass A: identified (issue 9), bounds 2-20 kg; was 8
  # mass B (disk 1): identified (issue 9), bounds 5-60 kg; was 30
  # mass C (disk 2): identified (issue 9), bounds 2-40 kg; was 6
  # mass D: identified (issue 9), bounds 2-20 kg; was 8
  mass_kg: [2.213, 17.87, 35.81, 3.012]
  # Structural and support damping per station (journals A, D share one value, disks B, C another):
  # journals: identified (issue 9), bounds 50-3000 N s/m; was 500; disks: identified (issue 9), bounds 50-3000 N s/m; was 1000
  damping_n_s_per_m: [1216, 548.6, 548.6, 1216]
shaft:
  # k1 = 3EI/l1^3, k2 = 12EI/l2^3, k3 = 3EI/l3^3 (paper Eq. 6), identified directly; for steel
  # (E = 2.1e11 Pa) over the former segment lengths 0.338/0.537/0.338 m they are shafts of
  # 76/76/73 mm diameter.
  # k1: identified (issue 9), bounds 1e+06-3e+07 N/m; was 5.005e+06
  # k2: identified (issue 9), bounds 1e+06-3e+07 N/m; was 4.993e+06
  # k3: identified (issue 9), bounds 1e+06-3e+07 N/m; was 5.005e+06
  stiffness_n_per_m: [2.637e+07, 2.641e+07, 2.291e+07]
bearing:
  # radius R: identified (issue 9), bounds 0.015-0.06 m; was 0.04 m
  radius_m: 0.0506
  # length: L/D = 0.339 (identified (issue 9), bounds 0.2-0.5; was 0.500; 0.5 is the short-bearing limit)
  length_m: 0.03434
  # radial clearance C (C/R = 5.7 per mille): identified (issue 9), bounds 8e-05-0.0004 m; was 0.0002 m
  clearance_m: 0.0002906
  # oil viscosity: identified (issue 9), bounds 0.005-0.1 Pa s; was 0.0305 Pa s
  viscosity_pa_s: 0.06523
  contact_eccentricity_ratio: 0.95   # the model's journal-to-shell contact (design/model.md), not searched
  contact_stiffness_n_per_m: 5.0e8   # idem
rub:
  # A stator at disk 2 only. Its clearance delta from the bearing centre line:
  # identified (issue 9), bounds 5e-05-0.0006 m; was 0.0003 m
  clearance_m: {disk_b: null, disk_c: 0.0004508}
  stator_stiffness_n_per_m: 7.0e6    # Kc of the paper (its base case; 9e6 and 1.1e7 in its study)
  # Coulomb friction: identified (issue 9), bounds 0.05-0.3; was 0.1
  friction: 0.1855
  disk_radius_m: 0.15   # 300 mm disk: sets the sliding speed at the contact (textbook-size disk, not searched)
unbalance:
  # b3 = 0.1 mm is the paper's base case (0.2 and 0.3 mm in its study); disk 1 balanced.
  eccentricity_m: {disk_b: 0.0, disk_c: 0.1e-3}
  # phase held at 0: with disk 1 balanced it only shifts the time origin (identification: fixed)
  phase_deg: {disk_b: 0.0, disk_c: 0.0}
probes:
  sample_rate_hz: 10000.0
  noise_um: 0.5
gravity_m_per_s2: 9.81
