# A slow run-up of config/test_rig.yaml through everything it shows, for cascade plots:
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=run_up_4000
name: run_up_4000
description: >-
  Run-up from rest to 4000 r/min at 100 r/min/s (40 s) with the rub bar retracted (2 mm),
  then 10 s at 4000 r/min: the first critical (1X peak near 2000 r/min), the oil whirl at
  ~0.48X (linearly unstable from ~1700 r/min; during this run-up it takes until ~2500 r/min
  to grow, then tracks half speed) turning into oil whip locked near 31 Hz from about
  3800 r/min.
steps:
  - at_s: 0.0
    set: {speed_rpm: 4000.0, speed_ramp_rpm_per_s: 100.0, rub_clearance: 2.0e-3}
end_s: 50.0
