# A probe fault on a healthy test_rig: bearing D's y probe gap drifts at 10 um/s from 15 s
# (its zero moves; after ~100 s it would reach the +-1 mm range), healthy again at 40 s.
name: probe_drift_bearing_d
description: >-
  Run up at 200 r/min/s to 1500 r/min (rub bar retracted to 10 mm); bearing_d_y gap drift
  of 10 um/s from 15 s to 40 s; 10 s more healthy.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 15.0
    set: {probe_fault_channel: 8, probe_fault_kind: 4, probe_drift_um_per_s: 10.0}
  - at_s: 40.0
    set: {probe_fault_kind: 0}
end_s: 50.0
