# Settings of every design `quad synth` builds (order = build order). Each
# design's build function is registered in quad_control/synthesis/registry.py;
# its gain file is gains/<name>.yaml. Changing a value here and running
# `./quad synth --only <name>` regenerates that file.
designs:
  ch5_glover_doyle:
    design:
      weights:
        phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 1.0, omega_BT: 10.0}
        theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.25, omega_BT: 10.0}
        psi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.8, omega_BT: 10.0}
        z: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 10.0}
      w2: 1.0
      min_decay: 0.01
      backoff: 0.01
      gamma_tol: 1.0e-06
  ch5_lmi_full_order:
    design:
      weights:
        phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 1.0, omega_BT: 10.0}
        theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.25, omega_BT: 10.0}
        psi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.8, omega_BT: 10.0}
        z: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 10.0}
      w2: 1.0
      min_decay: 0.01
      backoff: 0.01
      coupling: 1.5
  ch5_structured:
    design:
      weights:
        phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 1.0, omega_BT: 10.0}
        theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.25, omega_BT: 10.0}
        psi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 0.8, omega_BT: 10.0}
        z: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 10.0}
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
  ch6_iloc_inner:
    design:
      faulty_motor: 3
      order: 2
      structure: full
      modes:
        healthy:
          weights:
            phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
            theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
            psi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
          w2: 0.1
          robust_to: []
        faulty:
          weights:
            phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 30.0}
            theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 30.0}
            psi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 3.0, omega_BT: 30.0}
          w2: 0.1
          robust_to: []
      initial: reduced_glover_doyle
      seed: 0
      random_starts: 2
      init_scale: 1.0
      min_decay: 0.5
      stabilisation_iterations: 200
      bfgs_iterations: 100
      polish_iterations: 300
      sampling_iterations: 3
      sampling_points: 0
      sampling_radius: 0.001
    certificates:
      detection_delay_s: 0.5
      mu: [1.04, 1.5, 3.0, 10.0, 30.0, 100.0]
      beta: [0.01, 0.5, 2.0, 10.0, 50.0]
      alpha_min: 0.001
      alpha_max: 1.0
      alpha_rtol: 0.01
      dwell_tolerance_s: 0.001
      dwell_initial_s: 1.0
      dwell_max_s: 60.0
      kappa: 10000.0
      seed_reference: {dwell_time_s: 0.63, average_dwell_time_s: 0.7106, alpha: 0.21, beta: 0.01, mu: 1.04}
    discretisation: {method: tustin, dt_s: 0.004, prewarp_rad_s: null}
  ch6_ilom_inner:
    design:
      faulty_motor: 3
      order: 3
      structure: full
      modes:
        healthy:
          weights:
            phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
            theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
            r: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 5.0, omega_BT: 50.0}
          w2: 0.1
          robust_to: []
        faulty:
          weights:
            phi: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 2.0, omega_BT: 20.0}
            theta: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 2.0, omega_BT: 20.0}
            r: {A_S: 0.0003, A_T: 0.05, M_S: 2.0, M_T: 2.0, omega_BS: 2.0, omega_BT: 20.0}
          w2: 0.1
          robust_to: [healthy]
      initial: reduced_glover_doyle
      seed: 0
      random_starts: 2
      init_scale: 1.0
      min_decay: 0.5
      stabilisation_iterations: 200
      bfgs_iterations: 100
      polish_iterations: 300
      sampling_iterations: 3
      sampling_points: 0
      sampling_radius: 0.001
    certificates:
      detection_delay_s: 0.1
      mu: [1.04, 1.5, 3.0, 10.0, 30.0, 100.0]
      beta: [0.01, 0.5, 2.0, 10.0, 50.0]
      alpha_min: 0.001
      alpha_max: 1.0
      alpha_rtol: 0.01
      dwell_tolerance_s: 0.001
      dwell_initial_s: 1.0
      dwell_max_s: 60.0
      kappa: 10000.0
      seed_reference: {dwell_time_s: 0.85, average_dwell_time_s: 1.1055, alpha: 0.04, beta: 0.01, mu: 1.04}
    discretisation: {method: tustin, dt_s: 0.004, prewarp_rad_s: null}
  ch6_outer_pi:
    design: {inner_bandwidth_rad_s: 3.5, separation_ratio: 5.0, damping: 0.7}
    discretisation: {method: tustin, dt_s: 0.02, prewarp_rad_s: null}
