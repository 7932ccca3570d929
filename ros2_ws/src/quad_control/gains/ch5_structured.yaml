format: quadft-gains/2
digest: sha256:ae79bf2d0cb88c88d0f6a54175feff1d7d3431324f093aafabad80215de3c5de
name: ch5_structured
kind: output_feedback
description: 'seed 5.3.1-5.3.2: fixed-order H-infinity controller by nonsmooth optimisation (role of hinfstruct / HIFOO)'
generated: '2026-12-16'
model:
  name: attitude_altitude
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
  states: [phi, theta, psi, z, p, q, r, vz]
  inputs: [f1, f2, f3, f4]
  outputs: [phi, theta, psi, z]
  matrices:
    healthy:
      a:
      - [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
      - [0.0, 0.0, 0.0, 0.0, -11.836734693877553, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, -11.836734693877553, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -6.590909090909092, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -0.12393162407420277]
      b:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, -52.04081632224939, 0.0, 52.04081632224939]
      - [-52.04081632224939, 0.0, 52.04081632224939, 0.0]
      - [4.310227272372685, -4.310227272372685, 4.310227272372685, -4.310227272372685]
      - [2.136752135228903, 2.136752135228903, 2.13675213700526, 2.13675213700526]
      c:
      - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
      d:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
controllers:
  healthy:
    a:
    - [-5.819057150956086, 1.876769302624774, -0.09983973393659576, -1.457837342943527, 3.737985748122776, 2.2640113027111153]
    - [0.3031830600053529, -3.500923932004624, 3.578691717758646, 1.2795521686010216, 1.388265492588143, -0.8394984502621373]
    - [-3.2017347551052495, 1.3628489967051287, -5.138587139079568, -0.19724069336693215, 0.20673567194253767, -2.280974696137158]
    - [1.859562015418364, -0.5504801150460068, -0.7771584225841424, -1.7930618855080995, -0.9941106870647274, 0.059953379045182796]
    - [-1.2285772206858177, 0.5371574494485324, -2.0609895885979572, 0.11488451034894549, -4.799907307518699, -0.5501111567376125]
    - [-2.697243956149236, 0.900616097084551, 0.4457259255971142, 0.5272469979576337, 0.2518595684422056, -2.8817554717004654]
    b:
    - [-1.9420836406900615, 0.6076512617370892, 0.8887611722844, 1.0924224664413864]
    - [0.41733017807014744, 0.6109620992797571, 0.39934298472894647, 2.684357817216403]
    - [-2.069237873726591, -0.10371558712364204, -0.016396631392244117, 1.222467336554996]
    - [0.23794938402937643, -0.4957865953409861, 1.7311773043715237, -3.4725911828890945]
    - [0.5126146266849763, -0.6654846005611449, -0.25515926063282707, -2.2136279741014873]
    - [-0.9212577551949541, -0.0033022016893966685, 0.9943935841678094, -0.49674207285710203]
    c:
    - [0.3361413649596132, -1.268445966258403, 0.9167339702419184, 0.31981284789830766, 0.13780458411583255, 0.07390544432298743]
    - [-0.3240457432415318, -1.2674812052223545, -1.6640039857314226, 1.2796531868971655, -1.8995357014206755, -3.5788752999314233]
    - [1.1111086806192807, -1.2592339616593626, -2.0755788713230885, -0.5088622259471591, 0.5013640835571846, -0.1474676422745808]
    - [-0.14996605778601646, -1.5884792603095315, 0.43926182260386193, -0.10942679053492815, -0.3675563281053162, 1.3614695667787253]
    d:
    - [0.24649791811831226, -0.31406961477090284, 0.7228922748033859, 0.8521039983634776]
    - [-1.1026486817338046, -0.27301633964152877, -0.5308750274838653, 0.9087978451462788]
    - [0.09585428753481347, 0.2729139485608304, 0.6230312313876017, 0.8961671986345379]
    - [0.6578217097336145, 0.45615227779518114, -0.7481453175995365, 0.8464689829843661]
    dt: null
discrete_controllers: {}
achieved:
  order: 6.0
  hinf_norm: 1.8285903222874
  hinf_peak_frequency_rad_s: 2.6776848316946826
  s_peak_db: 2.758380699847467
  s_peak_frequency_rad_s: 8.148034805434618
  t_peak_db: 0.8472739638927241
  t_peak_frequency_rad_s: 4.544892122020011
  loop_spectral_abscissa: -0.12404018326574344
seed_reference:
  order: 6
  hinf_norm: 1.936
  computing_time_s: 10.2
  hifoo_hinf_norm: 3.88
  hifoo_computing_time_s: 420.0
certificates: {}
settings:
  weights:
    phi:
      A_S: 0.0003
      A_T: 0.05
      M_S: 2.0
      M_T: 2.0
      omega_BS: 1.0
      omega_BT: 10.0
    theta:
      A_S: 0.0003
      A_T: 0.05
      M_S: 2.0
      M_T: 2.0
      omega_BS: 0.25
      omega_BT: 10.0
    psi:
      A_S: 0.0003
      A_T: 0.05
      M_S: 2.0
      M_T: 2.0
      omega_BS: 0.8
      omega_BT: 10.0
    z:
      A_S: 0.0003
      A_T: 0.05
      M_S: 2.0
      M_T: 2.0
      omega_BS: 3.0
      omega_BT: 10.0
  w2: 1.0
  min_decay: 0.01
  order: 6
  structure: full
  seed: 0
  random_starts: 4
  init_scale: 1.0
  stabilisation_iterations: 200
  bfgs_iterations: 100
  polish_iterations: 300
  sampling_iterations: 3
  sampling_points: 0
  sampling_radius: 0.001
  parametrisation:
    order: 6
    structure: full
    zero_outputs: []
    strictly_proper: false
    n_params: 100
solver:
  solver: quad_control.synthesis.structured_hinf
  method: spectral-abscissa BFGS, H-infinity BFGS (Lewis-Overton weak Wolfe), gradient sampling
  numpy_version: 2.4.6
  scipy_version: 1.17.1
  status: stabilised
  best_start: 3
  polish_iterations: 300
  polish_stop: iteration limit
  sampling_iterations: 3
  sampling_stop: iteration limit
  evaluations: 1963
  starts:
  - origin: random
    stabilised: true
    norm: 2.326659374777388
    iterations: 100
    evaluations: 259
    stop: iteration limit
  - origin: random
    stabilised: true
    norm: 6.9970613546989
    iterations: 100
    evaluations: 261
    stop: iteration limit
  - origin: random
    stabilised: true
    norm: 5.692949639313176
    iterations: 100
    evaluations: 241
    stop: iteration limit
  - origin: random
    stabilised: true
    norm: 1.9021297358909761
    iterations: 100
    evaluations: 291
    stop: iteration limit
provenance:
  quad_control: 0.1.0
  quad_sim: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  control: 0.10.2
  cvxpy: 1.9.3
  clarabel: 0.11.1
  slycot: 0.7.1
