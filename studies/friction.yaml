# The paper's Figures 4-5: the effect of the friction coefficient.
# Peak disk acceleration and peak machine slip against the building period T_s, for
# mu_R = mu_s in {0.01, 0.05, 0.10, 0.15, 0.20}, all four configurations. `fixed` does not
# depend on mu: it runs once per T_s (its rows share one run).
name: friction
description: Figures 4-5, friction coefficient (El Centro 1940, 20 s, 880 rpm)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
sweep:
  grid:
    - building.period: {start: 0.1, stop: 2.0, step: 0.05}     # T_s [s], 39 values
    - zip:                                                      # mu_R = mu_s
        isolators.machine.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
        isolators.building.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
