# Settings of every design `quad synth` builds (order = build order). Each
# design's build function is registered in quad_control/gains/registry.py;
# its gain file is gains/<name>.yaml. Changing a value here and running
# `./quad synth --only <name>` regenerates that file. `motors` asks for the design
# for a fault of each listed motor: gains/<name>_m<k>.yaml for each k other than
# design.faulty_motor, the image of <name> under the vehicle's symmetry taking its
# motor to k where the linearisation shows that symmetry exact (else synthesised);
# chapter 6 keeps the healthy controller and solves the switching certificates anew
# (see quad_control/synthesis/symmetry.py).
# Chapter 7 line searches use coarse grids here so the whole set builds in about a
# minute; the modules' DEFAULT_SPECS hold the finer grids (same optimum to < 1 %).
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
    notes: {order: 16 = 8 plant + 8 weight states (W1 and W3 first order per output); the seed's 20 counts a larger
        augmented plant., hinf_norm: 'Both full-order methods give gamma_opt = 1.8265 (Riccati) / 1.8277 (LMI) for
        Table 5.2''s weights on the plant-code model; the bound comes from W2 K S at high frequency, so the seed''s
        value is below what these weights allow. Built 1 % above the optimum (MATLAB''s default) on the plant shifted
        by 0.01 1/s (the integrators break hinfsyn''s rank conditions).'}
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
    notes: {order: 'Full order kept; the seed''s 11 comes from a rank truncation in its LMI controller reconstruction,
        not reproduced.', hinf_norm: 'Both full-order methods give gamma_opt = 1.8265 (Riccati) / 1.8277 (LMI) for
        Table 5.2''s weights on the plant-code model; the bound comes from W2 K S at high frequency, so the seed''s
        value is below what these weights allow. Ours is 1 % above that optimum; the seed''s LMI result was 22 %
        above its own.'}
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
    notes: {hinf_norm: 'Our optimiser (stabilisation, BFGS, gradient sampling, 4 seeded starts) reaches 1.829, 0.1
        % above the full-order bound 1.8265; hinfstruct''s 1.936 was a poorer local optimum.'}
  ch6_iloc_inner:
    motors: [1, 2, 3, 4]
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
    notes: {order: 'Chapter 6 prints no weights: ours (designs.yaml) follow 5.2.1 with first-order weights; the
        optimiser meets them at order 2 (both modes share one order).', healthy/s_peak_db: 'Chapter 6 prints no
        weights: ours (designs.yaml) follow 5.2.1 with first-order weights; different weights give a different S
        peak; same frequency region.', faulty/s_peak_db: 'Chapter 6 prints no weights: ours (designs.yaml) follow
        5.2.1 with first-order weights; the faulty loop is held at decay >= 0.5 1/s and a lower bandwidth weight.',
      faulty/s_peak_frequency_rad_s: Follows from our faulty-mode weight (omega_BS = 3 rad/s)., dwell_time_s: 'The
        pair admits a common quadratic Lyapunov function: any switching rate is stable; the bisection stops at its
        1 ms tolerance. The seed''s 0.63 s is a property of its controllers.', average_dwell_time_s: 'Smallest T_a*
        over the (mu, beta) grid with alpha bisected (Remark 5); the seed''s (mu, beta) = (1.04, 0.01) is infeasible
        for our controllers with T_D = 0.5 s. The seed''s 0.7106 s needs its alpha/beta swapped (see dwell_time.py).',
      adt_alpha: 'Bisected for the (mu, beta) that minimise T_a*.', adt_beta: See average_dwell_time_s., adt_mu: See
        average_dwell_time_s.}
  ch6_ilom_inner:
    motors: [1, 2, 3, 4]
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
    notes: {order: 'Chapter 6 prints no weights: ours (designs.yaml) follow 5.2.1 with first-order weights; order
        3 is the lowest that holds the spinning faulty plant (no integrator in phi, theta, r there); the faulty
        controller is also required to stabilise the healthy plant (robust_to: [healthy]), so the loop stays stable
        while the detector lags a recovery.', dwell_time_s: 'Common quadratic Lyapunov function: any switching rate;
        bisection floor 1 ms. The seed''s 0.85 s is a property of its controllers.', average_dwell_time_s: Smaller
        than the seed's 1.1055 s because the faulty controller was designed to also stabilise the healthy plant;
        T_D = 0.1 s., adt_alpha: 'Bisected for the (mu, beta) that minimise T_a*; the seed''s 0.04 is its beta (alpha/beta
        swapped in the text).', adt_beta: Grid value minimising T_a*; the seed's 0.01 is its alpha (swapped)., adt_mu: Grid
        value minimising T_a*.}
  ch6_outer_pi:
    design: {inner_bandwidth_rad_s: 3.5, separation_ratio: 5.0, damping: 0.7}
    discretisation: {method: tustin, dt_s: 0.02, prewarp_rad_s: null}
  ch7_outer_pi:
    design: {inner_bandwidth_rad_s: 14.0, separation_ratio: 5.0, damping: 0.7}
    discretisation: {method: tustin, dt_s: 0.02, prewarp_rad_s: null}
    notes: {bandwidth_rad_s: 'Chapter 7 keeps the chapter-6 outer-loop procedure (7.5) for faster inner loops: the chapter-7
        attitude loops (frozen gains on both vertices, rotor lag compensated to 0.05 s) have -3 dB bandwidths of 11-43
        rad/s, so the outer loop is placed at 14 / 5 = 2.8 rad/s (4x below the slowest). The chapter-6 outer loop (0.7
        rad/s at w_n = 0.42 rad/s) took 3-5 s to make up a lift deficit: heave losses of 18-48 % at the LOE steps of
        Fig. 7.10 with gains that keep the lift to 0.3-1.5 %; 2.2 rad/s put the overshoot of the 28 s demand step into the
        32 s window (16 % fault-free); 3.4 and 4.0 rad/s lost the relaxed H-inf flight (its rotors already 30 % of the
        time on their limits).'}
  ch7_switched_hinf_min:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      g2_factor: 0.05
      thrust_row_faulty_factor: [null, 0.03]
      f_reading: repeat
      pole_radius: 200.0
      gamma_grid: [10.0, 30.0, 100.0, 400.0]
      refine_steps: 2
    notes: {thrust_row_faulty_factor: 'Ours, not the seed''s (its problem, reproduced by `python -m quad_control.synthesis.ch7`, keeps (7.87)): the faulty motor''s entry of the thrust rows of the degraded-mode F~_2 is 0.03 x the others'' (the seed''s 0.1), so the degraded gain restores the torque of a loss of effectiveness with motor 3 and keeps the lift: 1.000 of it at LOE 0.4 / 0.5 (seed weights 0.985 / 0.978). The healthy-mode weights are the seed''s.', rho: '`python -m quad_control.synthesis.ch7` solves the seed''s own problem (its gamma, no pole radius):
        rho = 21.703 vs 21.70. Our default adds a pole-radius constraint |s| < 200 rad/s (without it the optimum
        needs poles near -8000 rad/s and gains ~1e4 that no inner loop can run).', gamma: Line-search optimum of
        rho over gamma; the seed's gamma = 400 was a grid choice.}
  ch7_switched_hinf_relaxed:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      g2_factor: 0.05
      thrust_row_faulty_factor: [null, 0.03]
      f_reading: repeat
      pole_radius: 200.0
      gamma_grid: [10.0, 30.0, 100.0, 400.0]
      refine_steps: 2
      mu: 1.09
      mu_on_diagonal: true
    notes: {thrust_row_faulty_factor: 'Ours, not the seed''s (its problem, reproduced by `python -m quad_control.synthesis.ch7`, keeps (7.87)): the faulty motor''s entry of the thrust rows of the degraded-mode F~_2 is 0.03 x the others'' (the seed''s 0.1), so the degraded gain restores the torque of a loss of effectiveness with motor 3 and keeps the lift: 1.000 of it at LOE 0.4 / 0.5 (seed weights 0.985 / 0.978). The healthy-mode weights are the seed''s.', rho: '`python -m quad_control.synthesis.ch7` solves the seed''s own problem (its gamma, no pole radius):
        rho = 23.057 vs 23.06 (the mu inequality must hold for i = j too; dropping it gives 21.85). Our default
        adds a pole-radius constraint |s| < 200 rad/s (without it the optimum needs poles near -8000 rad/s and gains
        ~1e4 that no inner loop can run).', gamma: Line-search optimum; the seed fixed gamma = 100.}
  ch7_switched_h2_min:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      h2_disturbance: column
      thrust_row_faulty_factor: [null, 0.06]
      f_reading: repeat
      pole_radius: 200.0
      gamma_grid: [1.0, 10.0, 100.0]
      refine_steps: 0
    notes: {thrust_row_faulty_factor: 'Ours, not the seed''s (its problem, reproduced by `python -m quad_control.synthesis.ch7`, keeps (7.87)): the faulty motor''s entry of the thrust rows of the degraded-mode F~_2 is 0.06 x the others'' (the seed''s 0.1), so the degraded gain restores the torque of a loss of effectiveness with motor 3 and keeps the lift: 1.003-1.006 of it at LOE 0.4 / 0.5 (seed weights 0.997 / 0.995). The healthy-mode weights are the seed''s.', J: '`python -m quad_control.synthesis.ch7` solves the seed''s own problem (its gamma, no pole radius):
        J = 3.057 vs 3.05 (H~ read as one 9x1 column; the diagonal reading gives 4.63). J keeps falling as gamma
        decreases, so the search ends at the grid edge gamma = 1: the seed''s gamma = 200 is not a minimiser here.',
      gamma: Grid edge (see J).}
  ch7_switched_h2_relaxed:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      h2_disturbance: column
      thrust_row_faulty_factor: [null, 0.06]
      f_reading: repeat
      pole_radius: 200.0
      gamma_grid: [1.0, 10.0, 100.0]
      refine_steps: 0
      mu: 1.1
      mu_on_diagonal: true
    notes: {thrust_row_faulty_factor: 'Ours, not the seed''s (its problem, reproduced by `python -m quad_control.synthesis.ch7`, keeps (7.87)): the faulty motor''s entry of the thrust rows of the degraded-mode F~_2 is 0.06 x the others'' (the seed''s 0.1), so the degraded gain restores the torque of a loss of effectiveness with motor 3 and keeps the lift: 1.003-1.006 of it at LOE 0.4 / 0.5 (seed weights 0.997 / 0.995). The healthy-mode weights are the seed''s.', J: '`python -m quad_control.synthesis.ch7` solves the seed''s own problem (its gamma, no pole radius):
        J = 10.845 vs 10.86. As for the min-switching H2 design, J falls with gamma and the search ends at gamma
        = 1.', gamma: Grid edge (see J).}
  ch7_robust_h2_constant:
    motors: [1, 2, 3, 4]
    design: {faulty_motor: 3, degraded_effectiveness: 0.5, h2_disturbance: column, f_reading: repeat, pole_radius: 60.0,
      weights_mode: healthy, decay_rate: 4.0, thrust_row_faulty_factor: 0.1}
    notes: {h2_norm: 'Departs from the seed on purpose (+172 %). Reported as an H2 norm, as msfsyn''s h2opt is; pole
        region Re < -4 1/s and pole modulus < 60 rad/s. The seed''s "suitable weighting matrices" are not printed: the
        degraded-mode H2 weights reproduce its 2.82 (2.87, the synthesis default, tested) but their one gain pushes motor 3
        so hard (up to 1085 N per rad s) that the seed''s sensor noise drives it bang-bang and the vehicle is lost 2.1 s
        into Fig. 7.10 (with the modulus bound: 272, lost at 1.2 s). The healthy-mode weights (H2 6.61, gains <= 67) held
        the attitude but restored the pitch torque of a loss of effectiveness by lowering the opposite rotor: 14-19 % of the
        lift lost at LOE 0.4-0.5 (0.74-1.09 N short, heave error RMS 0.88 m/s). Ours: the healthy-mode weights with the
        faulty motor''s entry of the thrust rows of F penalised 10x less (thrust_row_faulty_factor 0.1, the reduced penalty
        (7.87) gives it in F~_2): H2 7.69, gains <= 84, 0.3-0.5 % of the lift lost (0.03 N), heave losses 8-11 % at the
        Fig. 7.10 steps with ch7_outer_pi.'}
  ch7_switched_hinf_output_feedback:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      young_bound: schur
      gamma_grid: [100.0, 700.0]
      epsilon_grid: [0.003, 0.063]
      refine_steps: 0
    notes: {rho: 'rho can never be below ||G1||^2 = 2.0808 for these weights, so the seed''s rho = 2 is impossible;
        the printed (7.47) bounds the cross term the wrong way and its controller violates (7.18). We use a sufficient
        bound: rho = 21.07 at the seed''s gamma and epsilon, 19.06 after the search.', gamma: 'Coarse grid {100,
        700} x epsilon {0.003, 0.063} in designs.yaml; the finer default grid gives the same optimum region.', epsilon: See
        gamma; the optimum sits at the grid's lower epsilon edge.}
  ch7_switched_hinf_output_feedback_poles:
    motors: [1, 2, 3, 4]
    design:
      faulty_motor: 3
      degraded_effectiveness: 0.5
      young_bound: schur
      gamma_grid: [100.0, 700.0]
      epsilon_grid: [0.003, 0.063]
      refine_steps: 0
      pole_radius: 100.0
    notes: {rho: 'Not the seed''s problem: Theorem 7.3.4 (sufficient form, as ch7_switched_hinf_output_feedback) plus the
        disk LMI of Chilali and Gahinet on every pair (controller i, vertex j) with P~_i of (7.41), |s| < 100 rad/s (the
        cross term bounded as in (7.47)). The unconstrained design needs controller poles at -22136 and -3606 rad/s,
        beyond the 250 Hz loop; this one has every controller pole within 40 rad/s and every frozen closed-loop pole
        within 28 rad/s, at rho = 22.20 against 19.06 unconstrained (the seed''s printed 2 is below the floor ||G1||^2 =
        2.08). |s| < 60 rad/s is infeasible on this grid. Not yet flyable: closed at 250 Hz (Tustin) with the plant''s rotor
        lag, which no chapter-7 design model has, the loop is slowly unstable (spectral radius 1.0032-1.0036 per period;
        1.0014-1.0019 with the lag compensated to 0.05 s; 0.983 without the lag), as the unconstrained design is
        (1.0030-1.0046): the next step is the lag in the design model.', gamma: 'Coarse grid {100, 700} x epsilon {0.003, 0.063}, as
        for the unconstrained design.'}
