# The fault matrix the package's classifier is scored on (`evaluate`, docs/evaluate.md): the
# TUNING matrix, on which the shipped rules' thresholds were chosen.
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
# The monitor is never told a rub gap (tell_rub_clearance: false on both rigs): rub is found
# from the signals alone, as on a machine whose rub is accidental.
#
# test_rig (the Bently-type kit of issue 8): whirl from the linear threshold (~1690-1710
# r/min) at 0.49-0.50X, entrained at exactly 1/2X at constant speed; whip locked near 31 Hz
# from ~3800 r/min; disk 2 hangs 0.268 mm below the bearing centre line, so "tightening the
# rub bar" (rub_clearance 0.266 mm) touches the bottom of its orbit. Whirl reaches ~0.4 mm
# pk-pk at disk 2 and whip ~1.1 mm around that sag: scenarios meant to be free of rub
# retract the bar to 10 mm.
rigs:
  test_rig:
    config: test_rig.yaml
    # Lock measured from noise-free constant-speed runs of the new rig (journal line, bar
    # retracted): whirl at 25.0 Hz = 0.50X at 3000 and 29.5 Hz = 0.49X at 3600 r/min; whip at
    # 30.2 Hz at 3800, 30.7 Hz at 4000, 31.6 Hz at 4500 r/min. Transition band +-4 %: 1/2X
    # between 29.3 and 31.7 Hz (3514-3806 r/min) is not scored as whirl or whip.
    lock_hz: 30.5
    lock_band: 0.04
    # Linear stability threshold computed from the model (`python -m rotor_rig_sim.core.linear
    # config/test_rig.yaml`): ~1690 r/min, whirl at 0.49X.
    subsync_min_fraction: 0.05   # 5 um forward sub-synchronous journal radius (C = 0.1 mm)
    rub_min_fraction: 0.01
    tell_rub_clearance: false    # rub from the signals alone
    diagnostics:
      # only what is specific to test_rig, as config/diagnostics.yaml
      first_natural_hz: 31.0
      # The rub bar is at disk 2 only; rub is judged from 2 um of 1X on, as
      # config/diagnostics.yaml says why.
      rules: {rub_stations: [disk_c], rub_min_1x_um: 2.0}
  paper_rig_handtuned:
    config: paper_rig_handtuned.yaml
    # Whip locks near 70 Hz (66.8 Hz at 9000 r/min free, 69-74 Hz at 9000-11000 r/min on the
    # 0.3 mm stator); band +-5 %: 1/2X between 66.5 and 73.5 Hz (7980-8820 r/min) not
    # scored as whirl or whip. Linear threshold from the model: 5685 r/min (595 rad/s).
    lock_hz: 70.0
    lock_band: 0.05
    subsync_min_fraction: 0.02   # 4 um (C = 0.2 mm)
    rub_min_fraction: 0.01
    tell_rub_clearance: false    # rub from the signals alone
    diagnostics:
      first_natural_hz: 70.0
      # The stator is at disk 2 only. Below ~1300 r/min 1X is under 3 um; with 3 um probe
      # noise the rub indicators (2X/3X ratio, reverse energy) are then noise, so rub is
      # judged from 5 um of 1X on.
      rules: {rub_stations: [disk_c], rub_min_1x_um: 5.0}

scenarios:
  # ------------------------------------------------------------ test_rig, healthy
  - {name: tr_healthy_800, rig: test_rig, seed: 101, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 800}, end_s: 80}
  - {name: tr_healthy_1200, rig: test_rig, seed: 108, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 1200}, end_s: 60}
  - {name: tr_healthy_1600, rig: test_rig, seed: 102, noise_um: [0.5, 3.0], healthy: true,
     description: "just below the whirl threshold (~1700 r/min)", start: {speed_rpm: 1600}, end_s: 80}
  - {name: tr_healthy_preload_2000, rig: test_rig, seed: 103, noise_um: [0.5, 3.0], healthy: true,
     description: "at the first critical, whirl held off by a 1 N preload of the fluid bearing",
     start: {speed_rpm: 2000, bearing_preload_n: 1.0}, end_s: 80}
  - {name: tr_healthy_preload_2400, rig: test_rig, seed: 104, noise_um: [0.5, 3.0], healthy: true,
     description: "above the unloaded threshold, the bearing preloaded (2 N: threshold ~2800 r/min)",
     start: {speed_rpm: 2400, bearing_preload_n: 2.0}, end_s: 80}
  - name: tr_runup_preload_2400
    rig: test_rig
    seed: 105
    noise_um: [0.5, 3.0]
    healthy: true
    description: run-up from rest through the first critical to 2400 r/min, bearing preloaded (2 N)
    from_rest: true
    start: {speed_rpm: 0, bearing_preload_n: 2.0}
    steps: [{at_s: 0.0, set: {speed_rpm: 2400, speed_ramp_rpm_per_s: 100}}]
    end_s: 40
  - name: tr_coastdown_1600
    rig: test_rig
    seed: 106
    noise_um: [0.5, 3.0]
    healthy: true
    description: coast-down from 1600 to 300 r/min
    start: {speed_rpm: 1600}
    steps: [{at_s: 5.0, set: {speed_rpm: 300, speed_ramp_rpm_per_s: 100}}]
    end_s: 25
  - name: tr_eccentricity_sweep_1600
    rig: test_rig
    seed: 107
    noise_um: [0.5, 3.0]
    healthy: true
    description: unbalance of disk 2 stepped up below the threshold, bar retracted
    start: {speed_rpm: 1600, disk2_eccentricity: 0.02e-3, rub_clearance: 10.0e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.05e-3, 0.1e-3, 0.15e-3], first_at_s: 15, every_s: 15}
    end_s: 60

  # ------------------------------------------------------------ test_rig, whirl and whip
  - {name: tr_whirl_1800, rig: test_rig, seed: 111, noise_um: [0.5, 3.0],
     description: "light whirl just above the threshold",
     start: {speed_rpm: 1800, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whirl_2000, rig: test_rig, seed: 117, noise_um: [0.5, 3.0],
     start: {speed_rpm: 2000, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whirl_2400, rig: test_rig, seed: 112, noise_um: [0.5, 3.0],
     start: {speed_rpm: 2400, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whirl_3000, rig: test_rig, seed: 118, noise_um: 0.5,
     start: {speed_rpm: 3000, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whip_4000, rig: test_rig, seed: 113, noise_um: [0.5, 3.0],
     start: {speed_rpm: 4000, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: tr_whip_4500, rig: test_rig, seed: 114, noise_um: 0.5,
     start: {speed_rpm: 4500, rub_clearance: 10.0e-3}, end_s: 30}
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
  - name: tr_whirl_then_whip_step
    rig: test_rig
    seed: 119
    noise_um: [0.5, 3.0]
    description: >-
      whirl at 1800 r/min, then the speed stepped to 4000 r/min at 400 r/min/s: the whip
      line near 31 Hz is a new line, not the whirl's that tracked speed
    start: {speed_rpm: 1800, rub_clearance: 10.0e-3}
    steps: [{at_s: 20.0, set: {speed_rpm: 4000, speed_ramp_rpm_per_s: 400}}]
    end_s: 45

  # ------------------------------------------------------------ test_rig, rub
  - {name: tr_light_rub_1500, rig: test_rig, seed: 121, noise_um: [0.5, 3.0],
     description: "rub bar tightened (0.266 mm), the bottom of disk 2's orbit touches",
     start: {speed_rpm: 1500, rub_clearance: 0.266e-3}, end_s: 30}
  - {name: tr_heavy_rub_1500, rig: test_rig, seed: 122, noise_um: [0.5, 3.0],
     description: "bar pushed into the disk's sag (0.24 mm): permanent contact",
     start: {speed_rpm: 1500, rub_clearance: 0.24e-3}, end_s: 30}
  - {name: tr_heavy_rub_2000, rig: test_rig, seed: 120, noise_um: 0.5,
     description: "bar at 0.24 mm at the critical: permanent contact, no whirl",
     start: {speed_rpm: 2000, rub_clearance: 0.24e-3}, end_s: 30}
  - name: tr_rub_onset_1500
    rig: test_rig
    seed: 123
    noise_um: [0.5, 3.0]
    description: healthy at 1500 r/min, the rub bar tightened from 2 mm to 0.266 mm at 15 s
    start: {speed_rpm: 1500, rub_clearance: 2.0e-3}
    steps: [{at_s: 15.0, set: {rub_clearance: 0.266e-3}}]
    end_s: 35
  - name: tr_eccentricity_sweep_rub
    rig: test_rig
    seed: 124
    noise_um: 0.5
    description: >-
      bar at 0.285 mm at 1600 r/min, unbalance of disk 2 stepped up until the disk's orbit
      reaches the bar once per turn
    start: {speed_rpm: 1600, rub_clearance: 0.285e-3, disk2_eccentricity: 0.02e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.05e-3, 0.1e-3, 0.2e-3], first_at_s: 12, every_s: 12}
    end_s: 48
  - {name: tr_whirl_light_rub_2400, rig: test_rig, seed: 125, noise_um: [0.5, 3.0],
     description: "whirl with the bar at the edge of its orbit (0.35 mm, intermittent contact)",
     start: {speed_rpm: 2400, rub_clearance: 0.35e-3}, end_s: 30}
  - {name: tr_whirl_rub_2200, rig: test_rig, seed: 126, noise_um: 0.5,
     description: "whirl running into the bar at 0.33 mm",
     start: {speed_rpm: 2200, rub_clearance: 0.33e-3}, end_s: 30}
  - {name: tr_whip_rub_4000, rig: test_rig, seed: 128, noise_um: [0.5, 3.0],
     description: "whip at 4000 r/min with the bar tightened (0.266 mm): the whip stays, smaller",
     start: {speed_rpm: 4000, rub_clearance: 0.266e-3}, end_s: 30}
  - {name: tr_whip_light_rub_4400, rig: test_rig, seed: 127, noise_um: 0.5,
     description: "whip at 4400 r/min with the bar at 0.4 mm",
     start: {speed_rpm: 4400, rub_clearance: 0.4e-3}, end_s: 30}
  - name: tr_stator_stiffness_sweep
    rig: test_rig
    seed: 129
    noise_um: 0.5
    description: whip at 4000 r/min with the bar at 0.266 mm, bar stiffness stepped up
    start: {speed_rpm: 4000, rub_clearance: 0.266e-3, stator_stiffness: 3.0e4}
    sweep: {parameter: stator_stiffness, values: [1.0e5, 3.0e5, 1.0e6], first_at_s: 12, every_s: 12}
    end_s: 48

  # ------------------------------------------------------------ test_rig, the paper's experiments
  - {name: tr_paper_experiment_1, rig: test_rig, seed: 131, noise_um: [0.5, 3.0],
     scenario: paper_experiment_1, from_rest: true, start: {speed_rpm: 0}}
  - {name: tr_paper_experiment_2, rig: test_rig, seed: 132, noise_um: [0.5, 3.0],
     scenario: paper_experiment_2, from_rest: true, start: {speed_rpm: 0}}
  - {name: tr_paper_experiment_3, rig: test_rig, seed: 133, noise_um: [0.5, 3.0],
     scenario: paper_experiment_3, from_rest: true, start: {speed_rpm: 0}}

  # ------------------------------------------------------------ paper_rig_handtuned, healthy
  - {name: pr_healthy_1000, rig: paper_rig_handtuned, seed: 208, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 1000}, end_s: 60}
  - {name: pr_healthy_2000, rig: paper_rig_handtuned, seed: 201, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 2000}, end_s: 75}
  - {name: pr_healthy_3500, rig: paper_rig_handtuned, seed: 202, noise_um: [0.5, 3.0], healthy: true,
     start: {speed_rpm: 3500}, end_s: 75}
  - {name: pr_healthy_4640, rig: paper_rig_handtuned, seed: 203, noise_um: [0.5, 3.0], healthy: true,
     description: "at the first bending frequency on rigid supports (77 Hz)",
     start: {speed_rpm: 4640}, end_s: 75}
  - {name: pr_healthy_5400, rig: paper_rig_handtuned, seed: 204, noise_um: [0.5, 3.0], healthy: true,
     description: "just below the whirl threshold (5685 r/min)", start: {speed_rpm: 5400}, end_s: 75}
  - name: pr_runup_5400
    rig: paper_rig_handtuned
    seed: 205
    noise_um: [0.5, 3.0]
    healthy: true
    from_rest: true
    start: {speed_rpm: 0}
    steps: [{at_s: 0.0, set: {speed_rpm: 5400, speed_ramp_rpm_per_s: 300}}]
    end_s: 30
  - name: pr_coastdown_5400
    rig: paper_rig_handtuned
    seed: 206
    noise_um: [0.5, 3.0]
    healthy: true
    start: {speed_rpm: 5400}
    steps: [{at_s: 3.0, set: {speed_rpm: 800, speed_ramp_rpm_per_s: 300}}]
    end_s: 25
  - name: pr_eccentricity_sweep_4640
    rig: paper_rig_handtuned
    seed: 207
    noise_um: [0.5, 3.0]
    healthy: true
    start: {speed_rpm: 4640, disk2_eccentricity: 0.05e-3}
    sweep: {parameter: disk2_eccentricity, values: [0.1e-3, 0.2e-3, 0.3e-3], first_at_s: 12, every_s: 12}
    end_s: 48

  # ------------------------------------------------------------ paper_rig_handtuned, whirl, whip, rub
  - {name: pr_whirl_6200, rig: paper_rig_handtuned, seed: 211, noise_um: [0.5, 3.0],
     description: "whirl clear of a retracted stator (10 mm)",
     start: {speed_rpm: 6200, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: pr_whirl_light_rub_6500, rig: paper_rig_handtuned, seed: 212, noise_um: 0.5,
     description: "whirl touching the 0.3 mm stator now and then",
     start: {speed_rpm: 6500}, end_s: 30}
  - {name: pr_whirl_rub_7000, rig: paper_rig_handtuned, seed: 213, noise_um: 0.5,
     start: {speed_rpm: 7000}, end_s: 30}
  - {name: pr_whip_9500, rig: paper_rig_handtuned, seed: 214, noise_um: [0.5, 3.0],
     description: "whip clear of a retracted stator (10 mm)",
     start: {speed_rpm: 9500, rub_clearance: 10.0e-3}, end_s: 30}
  - {name: pr_whip_rub_10000, rig: paper_rig_handtuned, seed: 215, noise_um: [0.5, 3.0],
     start: {speed_rpm: 10000}, end_s: 30}
  - {name: pr_whip_rub_13000, rig: paper_rig_handtuned, seed: 216, noise_um: 0.5,
     start: {speed_rpm: 13000}, end_s: 30}
  - name: pr_runup_10500
    rig: paper_rig_handtuned
    seed: 217
    noise_um: [0.5, 3.0]
    description: run-up from rest through the whirl band into whip with rub on the 0.3 mm stator
    from_rest: true
    start: {speed_rpm: 0}
    steps: [{at_s: 0.0, set: {speed_rpm: 10500, speed_ramp_rpm_per_s: 400}}]
    end_s: 36
  - name: pr_stator_tightened_10000
    rig: paper_rig_handtuned
    seed: 218
    noise_um: 0.5
    description: whip clear of the stator at 1 mm, stator brought in to 0.3 mm at 15 s
    start: {speed_rpm: 10000, rub_clearance: 1.0e-3}
    steps: [{at_s: 15.0, set: {rub_clearance: 0.3e-3}}]
    end_s: 35
  - name: pr_stator_stiffness_sweep
    rig: paper_rig_handtuned
    seed: 219
    noise_um: 0.5
    description: whip with rub at 10000 r/min, stator stiffness stepped
    start: {speed_rpm: 10000, stator_stiffness: 1.0e6}
    sweep: {parameter: stator_stiffness, values: [3.0e6, 7.0e6, 2.0e7], first_at_s: 10, every_s: 10}
    end_s: 40
