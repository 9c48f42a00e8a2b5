# The paper's Figure 8: the bearing stiffness divided by 100, over T_s, at mu = 0.1.
name: bearing_rigidity
description: Figure 8, bearing rigidity (K and K/100)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
set:
  isolators.machine.mu: 0.1
  isolators.building.mu: 0.1
sweep:
  grid:
    - machine.bearing_stiffness_scale: [1.0, 0.01]
    - building.period: {start: 0.1, stop: 2.0, step: 0.05}
