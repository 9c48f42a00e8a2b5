# The isolator comparison of studies/isolators.yaml over the record suite of
# studies/suite.yaml: which isolator protects this machine best, where, and at what
# displacement cost, record by record and in the mean (`rfbi stats`).
#
# The same six isolator types, parameters and four configurations as studies/isolators.yaml
# (equal isolation period 4 s, friction or characteristic strength 0.1 M g; that file states
# each choice), 880 rpm. The records and their scaling are studies/suite.yaml's: the 8
# library components (4 recordings, 2 horizontals each, with their verticals), each scaled
# by its least-squares factor to the ASCE 7-22 spectrum S_DS = 1.0 g, S_D1 = 0.6 g, T_L = 8 s
# over 0.1-2 s, the first 10 s. Not 8 independent motions: the mean is illustrative, the
# question is the ranking of the isolators (see studies/suite.yaml).
#
# Affordable: T_s at 7 points (0.2 to 2.0 s by 0.3 s) instead of 20;
# 8 records x 7 T_s x (6 types x 3 isolated configurations + fixed) = 1,064 runs.
name: isolators-suite
description: isolator types compared over 8 records scaled to ASCE 7 (S_DS 1.0 g, S_D1 0.6 g), 10 s, 880 rpm, T_b = 4 s
set:
  excitation.duration: 10.0
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
suite:
  records: library
  scale: lsq
  target: asce7:sds=1.0,sd1=0.6,tl=8
  range: [0.1, 2.0]
  bounds: [0.25, 15.0]
sweep:
  grid:
    - building.period: {start: 0.2, stop: 2.0, step: 0.3}      # T_s [s], 7 values
    - cases:
        - {isolators.machine.type: rfbi, isolators.building.type: rfbi}
        - {isolators.machine.type: pure_friction, isolators.machine.mu: 0.10,
           isolators.building.type: pure_friction, isolators.building.mu: 0.10}
        - {isolators.machine.type: lrb, isolators.machine.period: 4.0, isolators.machine.damping: 0.08,
           isolators.building.type: lrb, isolators.building.period: 4.0, isolators.building.damping: 0.08}
        - {isolators.machine.type: lead_rubber, isolators.machine.period: 1.2649, isolators.machine.damping: 0.0253,
           isolators.machine.post_yield_ratio: 0.1, isolators.machine.yield_ratio: 0.1111,
           isolators.building.type: lead_rubber, isolators.building.period: 1.2649, isolators.building.damping: 0.0253,
           isolators.building.post_yield_ratio: 0.1, isolators.building.yield_ratio: 0.1111}
        - {isolators.machine.type: edf, isolators.machine.period: 4.0, isolators.machine.damping: 0.08,
           isolators.machine.mu: 0.10,
           isolators.building.type: edf, isolators.building.period: 4.0, isolators.building.damping: 0.08,
           isolators.building.mu: 0.10}
        - {isolators.machine.type: friction_pendulum, isolators.machine.period: 4.0, isolators.machine.mu: 0.10,
           isolators.building.type: friction_pendulum, isolators.building.period: 4.0, isolators.building.mu: 0.10}
