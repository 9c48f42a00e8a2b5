# The paper's Figure 7: a flexible shaft, EI / 100, against the paper's shaft, over T_s,
# at mu = 0.1 (the paper's value for Figures 10-11; the figure's own value is lost).
name: shaft_flexibility
description: Figure 7, shaft flexibility (EI and EI/100)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
set:
  isolators.machine.mu: 0.1
  isolators.building.mu: 0.1
sweep:
  grid:
    - machine.shaft.ei_scale: [1.0, 0.01]
    - building.period: {start: 0.1, stop: 2.0, step: 0.05}
