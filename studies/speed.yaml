# The paper's Figure 11: time histories of the disk acceleration of rotor-structure-rfbi
# at 1200 rpm (stable) and 2300 rpm (beyond the threshold speed of about 2150 rpm),
# T_s = 0.2 s, mu_s = 0.1. Histories land in <results>/histories/<unit_id>.parquet.
name: speed
description: Figure 11, speed of rotation (time histories at 1200 and 2300 rpm)
configurations: [rotor-structure-rfbi]
histories: true
set:
  building.period: 0.2
  isolators.building.mu: 0.1
  solver.output_dt: 0.005
sweep:
  machine.speed_rpm: [1200, 2300]
