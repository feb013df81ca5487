# A 4R-VSA arm on a particle task (k = n - m = 8 - 5 = 3) in a horizontal plane, minimum actuator
# velocity: the example of `pcc-plan optimize` for more than one degree of redundancy. The
# end effector moves 0.4 down and in while its translational compliance tightens.
name: planar_4r_particle_optimize
arm:
  name: planar-4r
  links:
    - {length: 0.4}
    - {length: 0.3}
    - {length: 0.2}
    - {length: 0.1}
  joint_limits:
    min: [-pi, -2.8, -2.8, -2.8]
    max: [pi, 2.8, 2.8, 2.8]
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
task:
  coordinates: particle
  path:
    kind: linear
    start: {position: [0.5, 0.3], compliance: [0.1, 0.1]}
    end: {position: [0.3, -0.1], compliance: [0.05, 0.05]}
criterion: actuator
boundary: free
# a bent arm with moderate compliances, projected onto x(0) holding q_p1
initial:
  q0: [10, 60, 50, 40, 1, 0.5, 0.3, 0.5]
  units: deg
  hold: [1]
execution: {duration_s: 10, rate_hz: 1000}
