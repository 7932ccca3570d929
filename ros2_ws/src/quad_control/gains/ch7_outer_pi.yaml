format: quadft-gains/2
digest: sha256:833b9c868094c6f3019bfa736f3e465409e040ceabd4633b3e28c80ec20367c6
name: ch7_outer_pi
kind: pi
description: Outer translational-velocity PI loop of chapter 7 (7.5), bandwidth-separated from the chapter-7 inner loops (seed
  6.3.3)
generated: '2026-12-16'
model:
  name: translational
  args: {}
  vehicle:
    mass: 0.468
    gravity: 9.81
    arm_length: 0.255
    yaw_moment_coefficient: 0.03793
    inertia_xx: 0.0049
    inertia_yy: 0.0049
    inertia_zz: 0.0088
    rotational_drag: 0.058
    translational_drag: 0.058
    rotor_time_constant: 0.2
    min_rotor_force: 0.0
    max_rotor_force: 5.0
  modes: [healthy]
  states: [vx, vy, vz]
  inputs: [u_x, u_y, u_z]
  outputs: [vx, vy, vz]
  matrices:
    healthy:
      a:
      - [-0.12393162393162395, 0.0, 0.0]
      - [0.0, -0.12393162393162395, 0.0]
      - [0.0, 0.0, -0.12393162407420277]
      b:
      - [2.136752136752137, 0.0, 0.0]
      - [0.0, 2.136752136752137, 0.0]
      - [0.0, 0.0, 2.13675213700526]
      c:
      - [1.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0]
      - [0.0, 0.0, 1.0]
      d:
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0]
controllers:
  healthy:
    a:
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 0.0]
    b:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    c:
    - [0.9758148856693126, 0.0, 0.0]
    - [0.0, 0.9758148856693126, 0.0]
    - [0.0, 0.0, 0.9758148856693126]
    d:
    - [0.888094856939169, 0.0, 0.0]
    - [0.0, 0.888094856939169, 0.0]
    - [0.0, 0.0, 0.888094856939169]
    dt: null
discrete_controllers:
  healthy:
    a:
    - [1.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0]
    - [0.0, 0.0, 1.0]
    b:
    - [0.02, 0.0, 0.0]
    - [0.0, 0.02, 0.0]
    - [0.0, 0.0, 0.02]
    c:
    - [0.9758148856693126, 0.0, 0.0]
    - [0.0, 0.9758148856693126, 0.0]
    - [0.0, 0.0, 0.9758148856693126]
    d:
    - [0.8978530057958621, 0.0, 0.0]
    - [0.0, 0.8978530057958621, 0.0]
    - [0.0, 0.0, 0.8978530057958621]
    dt: 0.02
achieved:
  kp: 0.888094856939169
  ki: 0.9758148856693126
  natural_frequency_rad_s: 1.4439787193821265
  bandwidth_rad_s: 2.799999999999997
  sensitivity_bandwidth_rad_s: 1.4243576174228505
  sensitivity_peak_db: 0.0024361678343551726
  sensitivity_peak_rad_s: 9.383406089274935
  separation_ratio: 5.000000000000005
  discrete_spectral_radius/healthy: 0.9798138396150942
seed_reference: {}
certificates: {}
settings:
  inner_bandwidth_rad_s: 14.0
  separation_ratio: 5.0
  damping: 0.7
  bandwidth_definition: -3 dB frequency of T = L / (1 + L)
  discretisation:
    method: tustin
    dt_s: 0.02
    prewarp_rad_s: null
solver:
  method: analytic pole placement; w_n by scipy.optimize.brentq
  scipy_version: 1.17.1
provenance:
  quad_control: 0.1.0
  quad_sim: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  control: 0.10.2
  cvxpy: 1.9.3
  clarabel: 0.11.1
  slycot: 0.7.1
