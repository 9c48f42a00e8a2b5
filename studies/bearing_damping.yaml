# The paper's Figure 9: the bearing damping divided by 3, over T_s, at mu = 0.1.
name: bearing_damping
description: Figure 9, bearing damping (C and C/3)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
set:
  isolators.machine.mu: 0.1
  isolators.building.mu: 0.1
sweep:
  grid:
    - machine.bearing_damping_scale: [1.0, 0.333333333333]
    - building.period: {start: 0.1, stop: 2.0, step: 0.05}
