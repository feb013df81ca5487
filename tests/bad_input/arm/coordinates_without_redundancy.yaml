# arms/anthropomorphic_3r.yaml with one fault: general task coordinates, which three joints cannot follow.
arm:
  name: anthropomorphic-3r        # l = 0.46, 0.43, 0.11 of the reach; weight proportional to length
  links:
    - {length: 0.46, weight: 0.46, com: 0.5}
    - {length: 0.43, weight: 0.43, com: 0.5}
    - {length: 0.11, weight: 0.11, com: 0.5}
  gravity: [0, -1]
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
runtime:
  coordinates: general
  criterion: actuator
  gain: 200
  null_gain: 10
  joint_rate: {angle: 10, compliance: 200}
  actuator: {primary: [-2pi, 2pi], rate: 20}
  # the simulator's plant (sim/plant.h): uniform rods, b = 0.05, T_a = 5 ms
  dynamics: {joint_damping: 0.05, actuator_time_constant: 0.005}
