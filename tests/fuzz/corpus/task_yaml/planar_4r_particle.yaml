# 4R-VSA particle task (k = n - m = 8 - 5 = 3) in a horizontal plane, minimum joint velocity
# (W = I). The compliance shrinks to about half along the path and q_c1 reaches its lower limit
# 0.001 at t = 0.09 and stays there to the end: one saturation event, no release.
name: planar_4r_particle
arm:
  name: planar-4r
  links:
    - {length: 0.1726}
    - {length: 0.2763}
    - {length: 0.2968}
    - {length: 0.1609}
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
task:
  coordinates: particle
  path:
    kind: linear
    start: {position: [-0.1478, 0.5817], compliance: [[0.09511, 0.01434], [0.01434, 0.01775]]}
    end: {position: [-0.2364, 0.5240], compliance: [[0.05059, 0.007627], [0.007627, 0.009440]]}
criterion: joint
# projected onto x(0) holding q_p1
initial:
  q0: [99.87, 70.03, -81.30, -64.19, 0.005702, 0.4698, 0.08883, 0.4172]
  units: deg
  hold: [1]
execution: {duration_s: 10, rate_hz: 1000}
