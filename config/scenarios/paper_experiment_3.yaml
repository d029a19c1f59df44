# The paper's third experiment (4000 r/min, oil whip locked near 31 Hz; tightening the rub
# bar lowers the whip but does not remove it) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_3
name: paper_experiment_3
description: >-
  The paper's 4000 r/min experiment, at the same speed on test_rig (no mapping needed:
  test_rig whips at ~31 Hz from about 3800 r/min, ~2 mm pk at 4000 r/min, larger than 1X
  at 66.7 Hz). Run up at 200 r/min/s to 4000 r/min (20 s, through the first critical and
  the 2450-3600 r/min whirl band) with the rub bar retracted (2 mm), let the whip settle,
  tighten the rub bar at 30.0 s (rub_clearance 0.05 mm: permanent contact); the whip stays
  locked near 31 Hz with a smaller amplitude. Continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 4000.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 30.0
    set: {rub_clearance: 0.05e-3}
end_s: 45.0
