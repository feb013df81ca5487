# The 5R-VSA arm of tasks/planar_5r_general.yaml and planar_5r_particle.yaml (thesis sec. 2.6) in
# a horizontal plane, and the settings pcc-rt plays its plans with (docs/arm_format.md): general
# task coordinates (x, y, psi and the 3 x 3 compliance), the static feedforward (no dynamics
# section: the links' masses are not given).
arm:
  name: planar-5r
  links:
    - {length: 0.4}
    - {length: 0.3}
    - {length: 0.15}
    - {length: 0.1}
    - {length: 0.05}
  vsa: {profile: exponential, phi: [0, pi/2], compliance: [0.001, 10]}
runtime:
  coordinates: general
  criterion: actuator
  gain: 200
  null_gain: 10
  joint_rate: {angle: 10, compliance: 200}
  actuator: {primary: [-2pi, 2pi], rate: 20}
