# A slow run-up of config/test_rig.yaml through everything it shows, for cascade plots:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=run_up_4000
name: run_up_4000
description: >-
  Run-up from rest to 4000 r/min at 100 r/min/s (40 s) with the rub bar retracted (2 mm),
  then 10 s at 4000 r/min: the first critical (~1900 r/min, 1X peak), the oil whirl band at
  ~0.48X (about 2450-3600 r/min on test_rig; the paper saw whirl at 1800-2000 r/min, below
  what this short-bearing model allows, ~1.25x its whip frequency) and oil whip locked near
  31 Hz from about 3800 r/min.
steps:
  - at_s: 0.0
    set: {speed_rpm: 4000.0, speed_ramp_rpm_per_s: 100.0, rub_clearance: 2.0e-3}
end_s: 50.0
