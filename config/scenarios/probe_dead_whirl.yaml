# Oil whirl on test_rig with the monitored plane's x probe dead: disk_c_x reads 0 um from
# 5 s on, the monitor judges the whirl from disk_b (its fall-back plane).
name: probe_dead_whirl
description: >-
  Run up at 200 r/min/s to 2000 r/min (rub bar retracted to 10 mm) where oil whirl grows
  to 25-40 um; disk_c_x dead from 5 s to the end (60 s).
steps:
  - at_s: 0.0
    set: {speed_rpm: 2000.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 5.0
    set: {probe_fault_channel: 5, probe_fault_kind: 1}
end_s: 60.0
