# The paper's Figure 6: the effect of the mass ratio (m_bs + sum m_i) / m_R from 5 to 200,
# with m_bR / m_R = 1 and m_i = m_bs, at T_s = 0.2, 1.0, 2.0 s and mu = 0.20 and 0.01.
name: mass_ratio
description: Figure 6, mass ratio (m_bs + sum m_i) / m_R
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
set:
  isolators.machine.mat_mass_ratio: 1.0
sweep:
  grid:
    - building.period: [0.2, 1.0, 2.0]                              # T_s [s]
    - zip:
        isolators.machine.mu: [0.20, 0.01]
        isolators.building.mu: [0.20, 0.01]
    - building.total_mass_ratio: {start: 5, stop: 200, num: 9, log: true}
