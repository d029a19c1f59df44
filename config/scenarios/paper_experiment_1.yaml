# The paper's first experiment (1800 r/min, light oil whirl; tightening the rub bar removes
# the whirl) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_1
name: paper_experiment_1
description: >-
  The paper's 1800 r/min experiment (light oil whirl near 0.5X, gone after the rub bar is
  tightened), mapped to 2600 r/min on test_rig: this short-bearing model cannot whirl below
  about 1.25x its whip frequency (~31 Hz), so test_rig whirls at ~0.48X only from about
  2450 to 3600 r/min, and 2600 r/min is the paper's "just above the whirl threshold".
  Run up at 200 r/min/s to 2600 r/min (13 s) with the rub bar retracted (2 mm), let the
  whirl settle, tighten the rub bar at 26.81 s (rub_clearance 0.05 mm: permanent contact,
  the whirl disappears within a second or two, 2X/3X rub harmonics appear), continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 2600.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 26.81
    set: {rub_clearance: 0.05e-3}
end_s: 41.81
