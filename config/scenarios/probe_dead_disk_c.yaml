# A probe fault on a healthy test_rig (issue 10 point 3): disk 2's x probe goes dead
# (reads 0 um) for 20 s, then comes back. Truth stays normal; the monitor reports disk_c in
# `probes` and judges from the other planes.
#   ros2 run rotor_monitoring rig_sim --ros-args -p scenario_file:=probe_dead_disk_c
name: probe_dead_disk_c
description: >-
  Run up at 200 r/min/s to 1500 r/min (below the whirl threshold, rub bar retracted to
  10 mm); disk_c_x dead from 15 s to 35 s; 10 s more healthy.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 15.0
    set: {probe_fault_channel: 5, probe_fault_kind: 1}
  - at_s: 35.0
    set: {probe_fault_kind: 0}
end_s: 45.0
