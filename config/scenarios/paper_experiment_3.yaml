# The paper's third experiment (4000 r/min, oil whip locked near 31 Hz; tightening the rub
# bar lowers the whip but does not remove it) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_3
name: paper_experiment_3
description: >-
  The paper's 4000 r/min experiment: oil whip locked at 31 Hz (0.47X), larger than 1X at
  66.7 Hz. Run up at 200 r/min/s to 4000 r/min (20 s, through the first critical near
  2000 r/min and the whirl from ~1700 r/min, whirl turning into whip) with the rub bar
  retracted (2 mm), let the whip settle, tighten the rub bar at 30.0 s (rub_clearance
  0.266 mm, as in experiments 1 and 2); the whip stays, smaller. Continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 4000.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 30.0
    set: {rub_clearance: 0.266e-3}
end_s: 45.0
