# The paper's second experiment (2000 r/min, whirl at 16 Hz; tightening the rub bar
# removes it) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_2
name: paper_experiment_2
description: >-
  The paper's 2000 r/min experiment (oil whirl at 16 Hz plus 1X, whirl gone and rub
  harmonics after the rub bar is tightened), mapped to 3000 r/min on test_rig: the model's
  whirl band is about 2450-3600 r/min (its threshold is ~1.25x the ~31 Hz whip frequency),
  and 3000 r/min is the paper's "well inside the whirl band" (whirl ~0.48X = 24 Hz).
  Run up at 200 r/min/s to 3000 r/min (15 s) with the rub bar retracted (2 mm), let the
  whirl settle, tighten the rub bar at 26.81 s (rub_clearance 0.05 mm: permanent contact,
  the whirl disappears within a second or two), continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 3000.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 26.81
    set: {rub_clearance: 0.05e-3}
end_s: 41.81
