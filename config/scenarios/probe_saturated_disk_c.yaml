# A probe fault on a healthy test_rig: disk 2 hangs ~0.27 mm below the centre line, so with
# a linear range of +-250 um its y probe sits on the rail (clipped), from 15 s to 35 s.
name: probe_saturated_disk_c
description: >-
  Run up at 200 r/min/s to 1500 r/min (rub bar retracted to 10 mm); disk_c_y saturated
  (clipped at +-250 um, below the disk's static sag) from 15 s to 35 s; 10 s more healthy.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 15.0
    set: {probe_fault_channel: 6, probe_fault_kind: 2, probe_fault_range_um: 250.0}
  - at_s: 35.0
    set: {probe_fault_kind: 0}
end_s: 45.0
