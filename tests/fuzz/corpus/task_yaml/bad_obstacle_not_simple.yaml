# expect: environment.obstacles[0].polygon: polygon is not simple
name: obstacle_not_simple
arm:
  name: anthropomorphic-3r        # l = 0.46, 0.43, 0.11 of the reach; weight proportional to length
  links:
    - {length: 0.46, weight: 0.46, com: 0.5}
    - {length: 0.43, weight: 0.43, com: 0.5}
    - {length: 0.11, weight: 0.11, com: 0.5}
  gravity: [0, -1]
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
task:
  coordinates: particle
  path: {kind: block, start: [0.3, 0.15], end: [0.7, 0.15], lambda2: 0.1}
criterion: actuator
initial: {elbow: up, psi: 0}      # psi = pi gives the second start of the thesis
execution: {duration_s: 10, rate_hz: 1000}
environment: {obstacles: [{polygon: [[0.5, 0], [0.6, 0.1], [0.6, 0], [0.5, 0.1]]}]}
