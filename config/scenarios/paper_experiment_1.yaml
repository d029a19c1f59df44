# The paper's first experiment (1800 r/min, light oil whirl; tightening the rub bar removes
# the whirl) on config/test_rig.yaml:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=paper_experiment_1
name: paper_experiment_1
description: >-
  The paper's 1800 r/min experiment, at the paper's speed: light oil whirl at 15 Hz (0.5X)
  beside 1X, gone after the rub bar is tightened. Run up at 200 r/min/s to 1800 r/min (9 s)
  with the rub bar retracted (2 mm), let the whirl build up (just above its threshold it
  grows slowly and settles near 40 s), tighten the rub bar at 46.81 s
  (rub_clearance 0.266 mm: the bar touches the bottom of disk 2's orbit, which hangs
  0.268 mm below the centre line; the whirl disappears, 2X/3X rub harmonics appear),
  continue 15 s.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1800.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 2.0e-3}
  - at_s: 46.81
    set: {rub_clearance: 0.266e-3}
end_s: 61.81
