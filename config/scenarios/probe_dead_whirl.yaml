# Oil whirl on test_rig with the monitored plane's x probe dead: disk_c_x reads 0 um from
# 5 s on; the monitor judges the whirl from disk_b (its fall-back plane).
name: probe_dead_whirl
description: >-
  Run up from rest at 100 r/min/s to 3400 r/min (rub bar retracted to 10 mm) through the
  first critical into the oil whirl that grows from ~2500 r/min and tracks half speed;
  disk_c_x dead from 5 s to the end (40 s).
steps:
  - at_s: 0.0
    set: {speed_rpm: 3400.0, speed_ramp_rpm_per_s: 100.0, rub_clearance: 10.0e-3}
  - at_s: 5.0
    set: {probe_fault_channel: 5, probe_fault_kind: 1}
end_s: 40.0
