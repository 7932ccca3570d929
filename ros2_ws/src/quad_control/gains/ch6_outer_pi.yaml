format: quadft-gains/2
digest: sha256:dfeb12e8ded59f9e10bb92e65c9a9b165dc7dff072cffd21be7aa2a757574743
name: ch6_outer_pi
kind: pi
description: Outer translational-velocity PI loop, bandwidth-separated from the inner loop (seed 6.3.3)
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
    - [0.08118213309395045, 0.0, 0.0]
    - [0.0, 0.08118213309395045, 0.0]
    - [0.0, 0.0, 0.08118213309395045]
    d:
    - [0.2148859597788403, 0.0, 0.0]
    - [0.0, 0.2148859597788403, 0.0]
    - [0.0, 0.0, 0.2148859597788403]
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
    - [0.08118213309395045, 0.0, 0.0]
    - [0.0, 0.08118213309395045, 0.0]
    - [0.0, 0.0, 0.08118213309395045]
    d:
    - [0.21569778110977983, 0.0, 0.0]
    - [0.0, 0.21569778110977983, 0.0]
    - [0.0, 0.0, 0.21569778110977983]
    dt: 0.02
achieved:
  kp: 0.2148859597788403
  ki: 0.08118213309395045
  natural_frequency_rad_s: 0.4164926126050677
  bandwidth_rad_s: 0.7
  sensitivity_bandwidth_rad_s: 0.39453335734722583
  sensitivity_peak_db: 0.01787505545204547
  sensitivity_peak_rad_s: 1.6451855064035024
  separation_ratio: 5.0
  discrete_spectral_radius/healthy: 0.9941766934615067
seed_reference: {}
certificates: {}
settings:
  inner_bandwidth_rad_s: 3.5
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
