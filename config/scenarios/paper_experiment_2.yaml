# The paper's second experiment (2000 r/min, whirl at 16 Hz; tightening the rub bar
# removes it) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_2
name: paper_experiment_2
description: >-
  The paper's 2000 r/min experiment, at the paper's speed: a medium oil whirl at 16.5 Hz
  beside 1X at 33.3 Hz, gone after the rub bar is tightened, with 2X/3X rub harmonics.
  Run up at 200 r/min/s to 2000 r/min (10 s) with the rub bar retracted (2 mm), let the
  whirl settle, tighten the rub bar at 26.81 s (rub_clearance 0.266 mm: the bar touches the
  bottom of disk 2's orbit for part of each turn), continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 2000.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 26.81
    set: {rub_clearance: 0.266e-3}
end_s: 41.81
