# The crank of thesis sec. 4.6 (ERRATA 7) turned by a 3R-VSA arm with other link lengths than the
# thesis's (0.45, 0.40, 0.15 instead of 0.46, 0.43, 0.11), to check the roadmap from traced
# self-motions against the psi chart on an arm the thesis does not print. Position (4.16),
# compliance (4.17)-(4.18) with aspect ratio gamma = 2, the large compliance along the crank arm.
# Cost (4.19) with W of (4.20) = the minimum actuator velocity criterion without gravity.
name: crank_3r_wrist15
arm:
  name: wrist15-3r-horizontal
  links:
    - {length: 0.45, weight: 0.45, com: 0.5}
    - {length: 0.40, weight: 0.40, com: 0.5}
    - {length: 0.15, weight: 0.15, com: 0.5}
  gravity: off
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
task:
  coordinates: particle
  path: {kind: crank, centre: [0.5, 0], radius: 0.2, lambda2: 0.1, gamma: 2, turns: 1}
criterion: actuator
boundary: periodic
initial: {elbow: up, psi: -1.74}  # inside the narrow feasible band of the start
execution: {duration_s: 4, rate_hz: 1000}
