# The paper's laboratory rig (a Bently-type rotor kit): first natural frequency ~31 Hz,
# first critical ~1900 r/min, oil whip at 4000 r/min near 31 Hz, a rub bar at disk 2.
#
# Values tuned with rotor_rig_sim.core.linear and constant-speed runs to reproduce:
#   - oil whip at 4000 r/min at ~31 Hz, larger than 1X (66.7 Hz);
#   - oil whirl at ~0.48X, here from about 2400 to 3600 r/min. The paper saw it at
#     1800-2000 r/min; this gravity-loaded short-bearing model cannot go unstable below
#     about 2.5 sqrt(g/C), i.e. 1.25 x the whip frequency, so this is as close as the model
#     allows with whip at 31 Hz (see README, "What each configuration reproduces");
#   - with the rub bar tightened (rub_clearance 0.05 mm, in permanent contact) whirl
#     disappears while whip persists with a smaller amplitude.
# Its bearings are deliberately loose and the oil viscous (a whirl-demonstration bearing):
# that is what puts the whirl threshold near the first critical.
name: test_rig
description: >-
  Laboratory double-disk rotor kit with two plain oil bearings and a rub bar at disk 2,
  as in the paper's experiments.
stations:
  # Journals with the lumped shaft mass, disk 1 (two standard disks on one hub), disk 2.
  mass_kg: [0.31, 1.15, 0.23, 0.31]
  damping_n_s_per_m: [7.8, 15.5, 15.5, 7.8]
shaft:
  # Steel shaft of 10 mm diameter, bearing span 0.74 m: 33.5 Hz on rigid supports;
  # whip locks at 30-31 Hz on the oil film, the first critical is near 1900 r/min.
  youngs_modulus_pa: 2.1e11
  segments:
    - {diameter_m: 0.01, length_m: 0.205}   # A-B
    - {diameter_m: 0.01, length_m: 0.326}   # B-C
    - {diameter_m: 0.01, length_m: 0.205}   # C-D
bearing:
  radius_m: 0.035
  length_m: 0.035        # L/D = 0.5
  clearance_m: 1.0e-3
  viscosity_pa_s: 0.4    # SAE 40 class oil at room temperature
  contact_eccentricity_ratio: 0.95
  contact_stiffness_n_per_m: 5.0e7   # journal mode ~12700 rad/s
rub:
  # The rub bar at disk 2, retracted (2 mm). "Tightening the rub bar" = rub_clearance
  # 0.05 mm, inside the disk's static position (~0.2 mm below centre): permanent contact,
  # ~7 N preload. Its friction cross-couples against forward whirl (removing it); the
  # stiffness is kept moderate so the tightened bar shifts the whip frequency little.
  clearance_m: {disk_b: null, disk_c: 2.0e-3}
  stator_stiffness_n_per_m: 5.0e4
  friction: 0.1
  disk_radius_m: 0.0375   # 75 mm rotor-kit disk: sets the sliding speed at the contact
unbalance:
  eccentricity_m: {disk_b: 0.0, disk_c: 0.2e-3}
  phase_deg: {disk_b: 0.0, disk_c: 0.0}
probes:
  sample_rate_hz: 10000.0
  noise_um: 0.5
gravity_m_per_s2: 9.81
