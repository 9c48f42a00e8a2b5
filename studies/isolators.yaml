# Which isolator protects this machine best, where, and at what displacement cost: every
# isolator type (docs/model.md section 4.1) at both sites, all four configurations, over
# the building period T_s, El Centro 1940 (20 s, N-S and vertical), 880 rpm.
#
# Equal isolation period 4 s and comparable damping and friction:
#   rfbi               T_b = 4 s, xi_b = 0.08, mu = 0.10 (the paper's)
#   pure_friction      mu = 0.10 (no restoring force)
#   lrb                T_b = 4 s, xi_b = 0.08 (no friction)
#   lead_rubber        post-yield period 4 s: alpha = 0.1, T_0 = 4 sqrt(0.1) = 1.2649 s;
#                      characteristic strength Q = (1 - alpha) F_y = 0.10 M g (F_y = 0.1111 M g,
#                      the RFBI's mu M g); xi = 0.0253 on T_0, the same damper c as the
#                      RFBI's 0.08 on 4 s (c = 2 xi omega_0 M)
#   edf                elastomer T_b = 4 s, xi_b = 0.08 (in series with the plate); plate mu = 0.10
#   friction_pendulum  T_b = 4 s (R = 3.976 m), mu = 0.10 (no viscous damper)
# `fixed` does not depend on the isolators: it runs once per T_s. The same comparison over
# the record suite: studies/isolators_suite.yaml.
name: isolators
description: isolator types compared (El Centro 1940, 20 s, 880 rpm, T_b = 4 s)
configurations: [fixed, rotor-structure-rfbi, rotor-rfbi-structure, rotor-rfbi-structure-rfbi]
sweep:
  grid:
    - building.period: {start: 0.1, stop: 2.0, step: 0.1}      # T_s [s], 20 values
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
