# expect: arm.vsa.phi[1]: expected a number, got '.inf'
arm:
  links:
    - {length: 0.46, weight: 0.46}
    - {length: 0.43, weight: 0.43}
    - {length: 0.11, weight: 0.11}
  gravity: [0, -1]
  vsa: {profile: exponential, phi: [0, .inf], compliance: [0.001, 10]}
task:
  path: {kind: block, start: [0.3, 0.15], end: [0.7, 0.15], lambda2: 0.1}
initial: {elbow: up}
