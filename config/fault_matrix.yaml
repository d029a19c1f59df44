# The fault matrix the package's classifier is scored on (`evaluate`, docs/evaluate.md).
#
# Every scenario runs offline through RigSimulator (the core the rig_sim node drives) and a
# DiagnosticsPipeline; its truth comes from the simulator (contact state for rub, the
# noise-free journal motion above the linear stability threshold for whirl/whip), never from
# the classifier. Seeds are fixed: the run is reproducible. A `noise_um` list runs the
# scenario once per probe-noise level (name suffix @<noise>um, seed + 1000 per level).
#
# Scenario keys: rig, seed, noise_um, healthy (counted for false alarms per hour; its
# truth must stay normal), start (live parameters at t = 0; the rotor starts at static
# equilibrium at start.speed_rpm, or at rest with from_rest), scenario (a shipped
# config/scenarios file: its steps and end_s), steps (as in a scenario file), sweep
# (parameter stepped through values: first_at_s, every_s), end_s, diagnostics
# (DiagnosticsSettings overrides for this scenario).
#
# Rub bar on test_rig: the shipped 2 mm "retracted" gap is NOT out of reach: oil whip at
# 4000 r/min grows to 2.3 mm at disk 2 and whirl above ~3400 r/min to 2.1 mm, so they run
# around the bar in contact. Scenarios meant to be free of rub retract it to 10 mm.
name: fault_matrix
description: >-
  Healthy runs at constant speed, run-ups and coast-downs through the first critical, oil
  whirl, oil whip, light and heavy rub, whirl + rub, whip + rub, the paper's rub-bar
  experiments, eccentricity and stator-stiffness sweeps, on test_rig and paper_rig at
  0.5 and 3 um probe noise.
# Windows whose end lies within this many shaft revolutions of a truth change (or of the
# start of a run) are not scored: one analysis window (32 rev) to fill with the new
# state, one more for the classifier's history.
grace_revolutions: 64
block_samples: 200      # 20 ms blocks at 10 kHz, as the rig_sim node publishes

rigs:
  test_rig:
    config: test_rig.yaml
    # Whip locks near 30 Hz (noise-free constant-speed runs, bar retracted: 30.2 Hz at
    # 3800, 30.7 Hz at 4000, 31.5 Hz at 4400 r/min, while whirl runs at 0.484-0.492X up to
    # 3700 r/min); transition band +-4 %: 1/2X between 28.8 and 31.2 Hz, i.e. 3456-3744
    # r/min, is not scored as whirl or whip.
    lock_hz: 30.0
    lock_band: 0.04
    # Linear stability threshold (computed from the model, rotor_rig_sim.core.linear): ~2370 r/min.
    subsync_min_fraction: 0.02   # 20 um forward sub-synchronous journal radius (C = 1 mm)
    rub_min_fraction: 0.01
    # The operator tells the monitor the rub-bar gap: the one set at the start of a run,
    # and the new one whenever a step moves the bar (as `ros2 param set rub_clearance_um`).
    tell_rub_clearance: true
    diagnostics:
      first_natural_hz: 31.0
      history_s: 10.0                   # as config/diagnostics.yaml
      rules: {rub_stations: [disk_c]}   # the rub bar is at disk 2 only
  paper_rig:
    # The hand-tuned paper_rig these scenarios were designed on (issue 9 identified new values
    # for config/paper_rig.yaml; its whirl starts lower and it has no locked whip).
    config: paper_rig_hand_tuned.yaml
    # Whip locks near 70 Hz (66.8 Hz at 9000 r/min free, 69-74 Hz at 9000-11000 r/min on the
    # 0.3 mm stator); band +-5 %: 1/2X between 66.5 and 73.5 Hz (7980-8820 r/min) not
    # scored as whirl or whip. Linear threshold from the model: 5685 r/min (595 rad/s).
    lock_hz: 70.0
    lock_band: 0.05
    subsync_min_fraction: 0.02   # 4 um (C = 0.2 mm)
    rub_min_fraction: 0.01
    tell_rub_clearance: true
    diagnostics:
      first_natural_hz: 70.0
      history_s: 10.0
      # The stator is at disk 2 only. Below ~1300 r/min 1X is under 3 um; with 3 um probe
      # noise the rub indicators (2X/3X ratio, reverse energy) are then noise, so rub is
      # judged from 5 um of 1X on.
      rules: {rub_stations: [disk_c], rub_min_1x_um: 5.0}

scenarios:
  # ------------------------------------------------------------ test_rig, healthy
  - {name: tr_healthy_800, rig: test_rig, seed: 101, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 800}, end_s: 80}
  - {name: tr_healthy_1100, rig: test_rig, seed: 108, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 1100}, end_s: 60}
  - {name: tr_healthy_1500, rig: test_rig, seed: 102, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 1500}, end_s: 80}
  - {name: tr_healthy_1950, rig: test_rig, seed: 103, noise_um: [0.5, 3.0], healthy: true,
     description: "at the first critical (1X peak)", start: {speed_rpm: 1950}, end_s: 80}
  - {name: tr_healthy_2250, rig: test_rig, seed: 104, noise_um: [0.5, 3.0], healthy: true,
     description: "just below the whirl threshold", start: {speed_rpm: 2250}, end_s: 80}
  - name: tr_runup_2300
    rig: test_rig
    seed: 105
    noise_um: [0.5, 3.0]
    healthy: true
    description: run-up from rest through the first critical to 2300 r/min
    from_rest: true
    start: {speed_rpm: 0}
    steps: [{at_s: 0.0, set: {speed_rpm: 2300, speed_ramp_rpm_per_s: 100}}]
    end_s: 45
  - name: tr_coastdown_2300
    rig: test_rig
    seed: 106
    noise_um: [0.5, 3.0]
    healthy: true
    description: >-
      up from 1800 to 2300 r/min, then a coast-down through the first critical to 300 r/min
      (a step start at 2300 r/min, so close to the whirl threshold, rings the barely damped
      whirl mode for seconds)
    start: {speed_rpm: 1800}
    steps:
      - {at_s: 0.0, set: {speed_rpm: 2300, speed_ramp_rpm_per_s: 100}}
      - {at_s: 10.0, set: {speed_rpm: 300}}
    end_s: 35
  - name: tr_eccentricity_sweep_1950
    rig: test_rig
    seed: 107
    noise_um: [0.5, 3.0]
    healthy: true
    description: unbalance of disk 2 stepped up at the critical, bar retracted
    start: {speed_rpm: 1950, disk2_eccentricity: 0.05e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.1e-3, 0.2e-3, 0.3e-3], first_at_s: 15, every_s: 15}
    end_s: 60

  # ------------------------------------------------------------ test_rig, whirl and whip
  - {name: tr_whirl_2700, rig: test_rig, seed: 111, noise_um: [0.5, 3.0],
     start: {speed_rpm: 2700, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whirl_3300, rig: test_rig, seed: 112, noise_um: 0.5,
     start: {speed_rpm: 3300, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whip_4200, rig: test_rig, seed: 113, noise_um: [0.5, 3.0],
     start: {speed_rpm: 4200, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whip_4600, rig: test_rig, seed: 114, noise_um: 0.5,
     start: {speed_rpm: 4600, rub_clearance: 10.0e-3}, end_s: 30}
  - name: tr_runup_4400
    rig: test_rig
    seed: 115
    noise_um: [0.5, 3.0]
    description: run-up from rest through the critical, the whirl band and into whip, bar retracted
    from_rest: true
    start: {speed_rpm: 0, rub_clearance: 10.0e-3}
    steps: [{at_s: 0.0, set: {speed_rpm: 4400, speed_ramp_rpm_per_s: 100}}]
    end_s: 54
  - name: tr_coastdown_4400
    rig: test_rig
    seed: 116
    noise_um: 0.5
    description: coast-down from whip at 4400 r/min through the whirl band to 1500 r/min
    start: {speed_rpm: 4400, rub_clearance: 10.0e-3}
    steps: [{at_s: 10.0, set: {speed_rpm: 1500, speed_ramp_rpm_per_s: 100}}]
    end_s: 45

  # ------------------------------------------------------------ test_rig, rub
  - {name: tr_heavy_rub_1500, rig: test_rig, seed: 121, noise_um: [0.5, 3.0],
     description: "rub bar tightened (0.05 mm), permanent contact, below the whirl threshold",
     start: {speed_rpm: 1500, rub_clearance: 0.05e-3}, end_s: 30}
  - {name: tr_heavy_rub_2200, rig: test_rig, seed: 122, noise_um: 0.5,
     start: {speed_rpm: 2200, rub_clearance: 0.05e-3}, end_s: 30}
  - name: tr_rub_onset_1500
    rig: test_rig
    seed: 123
    noise_um: [0.5, 3.0]
    description: healthy at 1500 r/min, the rub bar tightened from 2 mm to 0.05 mm at 15 s
    start: {speed_rpm: 1500, rub_clearance: 2.0e-3}
    steps: [{at_s: 15.0, set: {rub_clearance: 0.05e-3}}]
    end_s: 35
  - name: tr_eccentricity_sweep_rub
    rig: test_rig
    seed: 124
    noise_um: 0.5
    description: >-
      bar at 0.25 mm, unbalance of disk 2 stepped up at the critical until the disk touches
      it once per turn (0.5 mm; at 0.3 mm the orbit comes within 5 % of the bar without
      touching, where the rules' near-clearance indicator already reports rub)
    start: {speed_rpm: 1950, rub_clearance: 0.25e-3, disk2_eccentricity: 0.05e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.1e-3, 0.2e-3, 0.5e-3], first_at_s: 12, every_s: 12}
    end_s: 48
  - {name: tr_whirl_light_rub_2800, rig: test_rig, seed: 125, noise_um: [0.5, 3.0],
     description: "whirl with the bar at the edge of its orbit (intermittent contact)",
     start: {speed_rpm: 2800, rub_clearance: 1.3e-3}, end_s: 30}
  - {name: tr_whirl_rub_3000, rig: test_rig, seed: 126, noise_um: 0.5,
     description: "whirl running around the bar at 1.0 mm",
     start: {speed_rpm: 3000, rub_clearance: 1.0e-3}, end_s: 30}
  - {name: tr_whip_light_rub_4200, rig: test_rig, seed: 127, noise_um: 0.5,
     description: "whip with the bar at 2.9 mm (its orbit grows to reach it)",
     start: {speed_rpm: 4200, rub_clearance: 2.9e-3}, end_s: 30}
  - {name: tr_whip_rub_4000, rig: test_rig, seed: 128, noise_um: [0.5, 3.0],
     description: "whip at 4000 r/min with the bar at the shipped 2 mm",
     start: {speed_rpm: 4000, rub_clearance: 2.0e-3}, end_s: 30}
  - name: tr_stator_stiffness_sweep
    rig: test_rig
    seed: 129
    noise_um: 0.5
    description: whirl at 2800 r/min with the bar at 1.2 mm, stator stiffness stepped up
    start: {speed_rpm: 2800, rub_clearance: 1.2e-3, stator_stiffness: 3.0e4}
    sweep: {parameter: stator_stiffness, values: [1.0e5, 3.0e5, 1.0e6], first_at_s: 12, every_s: 12}
    end_s: 48

  # ------------------------------------------------------------ test_rig, the paper's experiments
  - {name: tr_paper_experiment_1, rig: test_rig, seed: 131, noise_um: [0.5, 3.0],
     scenario: paper_experiment_1, from_rest: true, start: {speed_rpm: 0}}
  - {name: tr_paper_experiment_2, rig: test_rig, seed: 132, noise_um: [0.5, 3.0],
     scenario: paper_experiment_2, from_rest: true, start: {speed_rpm: 0}}
  - {name: tr_paper_experiment_3, rig: test_rig, seed: 133, noise_um: [0.5, 3.0],
     scenario: paper_experiment_3, from_rest: true, start: {speed_rpm: 0}}

  # ------------------------------------------------------------ paper_rig, healthy
  - {name: pr_healthy_1000, rig: paper_rig, seed: 208, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 1000}, end_s: 60}
  - {name: pr_healthy_2000, rig: paper_rig, seed: 201, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 2000}, end_s: 75}
  - {name: pr_healthy_3500, rig: paper_rig, seed: 202, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 3500}, end_s: 75}
  - {name: pr_healthy_4640, rig: paper_rig, seed: 203, noise_um: [0.5, 3.0], healthy: true,
     description: "at the first bending frequency on rigid supports (77 Hz)",
     start: {speed_rpm: 4640}, end_s: 75}
  - {name: pr_healthy_5400, rig: paper_rig, seed: 204, noise_um: [0.5, 3.0], healthy: true,
     description: "just below the whirl threshold (5685 r/min)", start: {speed_rpm: 5400}, end_s: 75}
  - name: pr_runup_5400
    rig: paper_rig
    seed: 205
    noise_um: [0.5, 3.0]
    healthy: true
    from_rest: true
    start: {speed_rpm: 0}
    steps: [{at_s: 0.0, set: {speed_rpm: 5400, speed_ramp_rpm_per_s: 300}}]
    end_s: 30
  - name: pr_coastdown_5400
    rig: paper_rig
    seed: 206
    noise_um: [0.5, 3.0]
    healthy: true
    start: {speed_rpm: 5400}
    steps: [{at_s: 3.0, set: {speed_rpm: 800, speed_ramp_rpm_per_s: 300}}]
    end_s: 25
  - name: pr_eccentricity_sweep_4640
    rig: paper_rig
    seed: 207
    noise_um: [0.5, 3.0]
    healthy: true
    start: {speed_rpm: 4640, disk2_eccentricity: 0.05e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.1e-3, 0.2e-3, 0.3e-3], first_at_s: 12, every_s: 12}
    end_s: 48

  # ------------------------------------------------------------ paper_rig, whirl, whip, rub
  - {name: pr_whirl_6200, rig: paper_rig, seed: 211, noise_um: [0.5, 3.0],
     description: "whirl clear of a retracted stator (10 mm)",
     start: {speed_rpm: 6200, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: pr_whirl_light_rub_6500, rig: paper_rig, seed: 212, noise_um: 0.5,
     description: "whirl touching the 0.3 mm stator now and then",
     start: {speed_rpm: 6500}, end_s: 30}
  - {name: pr_whirl_rub_7000, rig: paper_rig, seed: 213, noise_um: 0.5,
     start: {speed_rpm: 7000}, end_s: 30}
  - {name: pr_whip_9500, rig: paper_rig, seed: 214, noise_um: [0.5, 3.0],
     description: "whip clear of a retracted stator (10 mm)",
     start: {speed_rpm: 9500, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: pr_whip_rub_10000, rig: paper_rig, seed: 215, noise_um: [0.5, 3.0],
     start: {speed_rpm: 10000}, end_s: 30}
  - {name: pr_whip_rub_13000, rig: paper_rig, seed: 216, noise_um: 0.5,
     start: {speed_rpm: 13000}, end_s: 30}
  - name: pr_runup_10500
    rig: paper_rig
    seed: 217
    noise_um: [0.5, 3.0]
    description: run-up from rest through the whirl band into whip with rub on the 0.3 mm stator
    from_rest: true
    start: {speed_rpm: 0}
    steps: [{at_s: 0.0, set: {speed_rpm: 10500, speed_ramp_rpm_per_s: 400}}]
    end_s: 36
  - name: pr_stator_tightened_10000
    rig: paper_rig
    seed: 218
    noise_um: 0.5
    description: whip clear of the stator at 1 mm, stator brought in to 0.3 mm at 15 s
    start: {speed_rpm: 10000, rub_clearance: 1.0e-3}
    steps: [{at_s: 15.0, set: {rub_clearance: 0.3e-3}}]
    end_s: 35
  - name: pr_stator_stiffness_sweep
    rig: paper_rig
    seed: 219
    noise_um: 0.5
    description: whip with rub at 10000 r/min, stator stiffness stepped
    start: {speed_rpm: 10000, stator_stiffness: 1.0e6}
    sweep: {parameter: stator_stiffness, values: [3.0e6, 7.0e6, 2.0e7], first_at_s: 10, every_s: 10}
    end_s: 40
