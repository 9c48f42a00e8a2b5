# A check of the agreement by construction (the report's finding F10-other-shaft): the default
# shaft (solid, 0.229 m across, 2.1 m long) was chosen so that rotor-structure-rfbi's threshold
# speed is the paper's 2150 rpm. This is a second shaft chosen the same way: solid, 0.30 m across,
# its length (2.945 m) set by bisection on the same threshold (2146 rpm at 2.95 m, 2154 rpm at
# 2.94 m: rfbi eigen --configuration rotor-structure-rfbi --set building.period=0.2
# --set isolators.machine.mu=0.1 --set isolators.building.mu=0.1). It runs the friction study's
# grid (the paper's Figures 4-5), so every friction finding can be judged with either shaft.
name: other_shaft
description: Figures 4-5 with a second shaft of the same threshold speed (0.30 m across, 2.945 m long)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
set:
  machine.shaft.outer_diameter: 0.30
  machine.shaft.length: 2.945
sweep:
  grid:
    - building.period: {start: 0.1, stop: 2.0, step: 0.05}     # T_s [s], 39 values
    - zip:                                                      # mu_R = mu_s
        isolators.machine.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
        isolators.building.mu: [0.01, 0.05, 0.10, 0.15, 0.20]
