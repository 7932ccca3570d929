format: quadft-gains/2
digest: sha256:25116ae737f0e6b36ccd5b9ec4f5a8edfa8503d6759e34cc2f0f8c8e02b8d835
name: ch6_iloc_inner_m1
kind: switched_output_feedback
description: 'seed 6.3.1 case A: ILOC healthy/faulty inner-loop structured H-infinity controllers [motor 1: faulty controller
  the rotation_z_180 image of ch6_iloc_inner''s, healthy controller shared]'
generated: '2026-12-16'
model:
  name: iloc_rotational
  args:
    faulty_motor: 1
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
  modes: [healthy, faulty]
  states: [phi, theta, psi, p, q, r]
  inputs: [f1, f2, f3, f4]
  outputs: [phi, theta, psi]
  matrices:
    healthy:
      a:
      - [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
      - [0.0, 0.0, 0.0, -11.836734693877553, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, -11.836734693877553, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, -6.590909090909092]
      b:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, -52.04081632224939, 0.0, 52.04081632224939]
      - [-52.04081632224939, 0.0, 52.04081632224939, 0.0]
      - [4.310227272372685, -4.310227272372685, 4.310227272372685, -4.310227272372685]
      c:
      - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
      d:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
    faulty:
      a:
      - [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
      - [0.0, 0.0, 0.0, -11.836734693877553, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0, -11.836734693877553, 0.0]
      - [0.0, 0.0, 0.0, 0.0, 0.0, -6.590909090909092]
      b:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, -52.04081632224939, 0.0, 52.04081632224939]
      - [0.0, 0.0, 52.04081632224939, 0.0]
      - [0.0, -4.310227272372685, 4.310227272372685, -4.310227272372685]
      c:
      - [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
      d:
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 0.0]
controllers:
  healthy:
    a:
    - [-16.255018623918748, 1.2593448466767938]
    - [4.4423936040311425, -8.44524839993233]
    b:
    - [0.15962776744622226, -0.27784652614216737, 7.80564895841854]
    - [0.11487151546904338, -0.21581695426565967, -4.089691313033329]
    c:
    - [-5.347239938876426, 2.1989656076989244]
    - [5.951115067163916, -1.2375108173965121]
    - [-5.089757250768147, 2.7064908679206745]
    - [5.633824796534571, -1.8446230737772122]
    d:
    - [-0.2868138545689956, -0.9584229771855663, 4.936064755285563]
    - [-0.9403863816105579, -0.02220444308063172, -4.968152420024066]
    - [-0.0756077575898956, 0.7337083577557288, 4.938824885786532]
    - [0.47322477468970336, 0.008585143261740424, -4.967648695893019]
    dt: null
  faulty:
    a:
    - [-8.56137979441439, 14.525307447654772]
    - [2.9605386348384712, -6.351065267553417]
    b:
    - [-0.9745389604170711, 5.408959835972476, -14.35351083012136]
    - [-0.8357618536816281, 2.294274917311486, 6.0099555173852215]
    c:
    - [0.0, 0.0]
    - [-1.7342114131867474, 3.196797645778898]
    - [-0.029542454356204926, -0.047744355998460615]
    - [-1.7161893117749416, 3.2432877685436123]
    d:
    - [0.0, 0.0, 0.0]
    - [-0.5551216685829368, 0.5886076329922999, -5.870628263182457]
    - [-0.30598765718397497, 1.117045324758753, 0.025231839800096387]
    - [0.6179853847806415, 0.5676408984329928, -5.8734073425854785]
    dt: null
discrete_controllers:
  healthy:
    a:
    - [0.9370684599712882, 0.004797836523011786]
    - [0.016924576567934058, 0.9668220266102032]
    b:
    - [0.0006195220968161595, -0.0010784863939360828, 0.030200909473221554]
    - [0.0004572669184542423, -0.0008583519483429078, -0.015823175306102374]
    c:
    - [-5.160376635849285, 2.1496594049522435]
    - [5.753386475840231, -1.2027055283009862]
    - [-4.906701013724307, 2.6493830153073747]
    - [5.440942428960079, -1.8005075609626882]
    d:
    - [-0.28796746410494184, -0.9564832576328252, 4.837921691471407]
    - [-0.9388258943471685, -0.024882431484370013, -4.868497201016563]
    - [-0.07656557176253685, 0.7352914138725983, 4.840554597067234]
    - [0.4745481716108975, 0.006338809471966774, -4.867981482423924]
    dt: 0.004
  faulty:
    a:
    - [0.9666594076260173, 0.056416060911210285]
    - [0.011498684523886313, 0.9752442337599697]
    b:
    - [-0.003927473212493761, 0.021534031400737313, -0.05577881817995526]
    - [-0.0033240793966865033, 0.009187898447671726, 0.023412166976046644]
    c:
    - [0.0, 0.0]
    - [-1.6869221114703064, 3.108309369801477]
    - [-0.029324471535707528, -0.047986716392484426]
    - [-1.6689331561993732, 3.154732411245873]
    d:
    - [0.0, 0.0, 0.0]
    - [-0.5570293387427456, 0.5846212775423459, -5.7848401514957795]
    - [-0.30585029056987606, 1.1165079055416907, 0.025496861977758693]
    - [0.6159650555309529, 0.5640621604952845, -5.7875776393992835]
    dt: 0.004
achieved:
  healthy/order: 2.0
  healthy/hinf_norm: 1.109644699925365
  healthy/hinf_peak_frequency_rad_s: 9.27369743299586
  healthy/s_peak_db: 2.6070033998654347
  healthy/s_peak_frequency_rad_s: 11.22876784099993
  healthy/t_peak_db: 0.356505484322625
  healthy/t_peak_frequency_rad_s: 4.4916417915767894
  healthy/loop_spectral_abscissa: -5.929005112101242
  faulty/order: 2.0
  faulty/hinf_norm: 0.972824615029901
  faulty/hinf_peak_frequency_rad_s: 8.838973074029353
  faulty/s_peak_db: 2.3240431889744984
  faulty/s_peak_frequency_rad_s: 9.388763378502324
  faulty/t_peak_db: 0.16920238958932038
  faulty/t_peak_frequency_rad_s: 1.8729695009744767
  faulty/loop_spectral_abscissa: -0.5470617976506763
  cross/healthy_plant/healthy_controller/spectral_abscissa: -5.929005112101242
  cross/healthy_plant/faulty_controller/spectral_abscissa: -0.547061797650674
  cross/faulty_plant/healthy_controller/spectral_abscissa: -1.4654429418948538
  cross/faulty_plant/faulty_controller/spectral_abscissa: -0.547061797650674
  order: 2.0
  dwell_time_s: 0.0009765625
  average_dwell_time_s: 5.238202576580093
  adt_alpha: 0.44291316269192343
  adt_beta: 2.0
  adt_mu: 3.0
  discrete_spectral_radius/healthy: 0.9769172439502407
  discrete_spectral_radius/faulty: 0.9978140447896148
seed_reference:
  order: 4
  healthy/s_peak_db: 2.96
  healthy/s_peak_frequency_rad_s: 11.0
  faulty/s_peak_db: 3.76
  faulty/s_peak_frequency_rad_s: 6.7
  dwell_time_s: 0.63
  average_dwell_time_s: 0.7106
  adt_alpha: 0.21
  adt_beta: 0.01
  adt_mu: 1.04
certificates:
  dwell_time_s: 0.0009765625
  dwell_time_lyapunov/healthy:
  - [318.0982751022862, 18.740091290139613, -8.724444278423848, 12.095492748352516, 1.1144520538019587, 0.2640123030570033,
    -2.6103737209238136, 6.075616319393748]
  - [18.740091290139613, 384.3456420480088, -13.158694547018534, -0.38405587699158517, 17.43864827795791, -3.0667032650674075,
    -21.92881742297812, -80.05673762748104]
  - [-8.724444278423848, -13.158694547018534, 89.80887294906312, -0.6145357563999225, -0.7089834185128255, 5.146355382471694,
    -6.040502699503509, 41.06306606568245]
  - [12.095492748352516, -0.38405587699158517, -0.6145357563999225, 3.306516688045029, 0.01864354559288516, -0.13163669857779436,
    -0.43325474281645127, -1.1585055854398794]
  - [1.1144520538019587, 17.43864827795791, -0.7089834185128255, 0.01864354559288516, 4.019045843894241, -0.16331474690612707,
    -1.4640928039239784, -5.804918807523354]
  - [0.2640123030570033, -3.0667032650674075, 5.146355382471694, -0.13163669857779436, -0.16331474690612707, 1.4043725271718837,
    -1.7526061998428482, 4.021181014297277]
  - [-2.6103737209238136, -21.92881742297812, -6.040502699503509, -0.43325474281645127, -1.4640928039239784, -1.7526061998428482,
    46.26757354074294, 11.244677835993224]
  - [6.075616319393748, -80.05673762748104, 41.06306606568245, -1.1585055854398794, -5.804918807523354, 4.021181014297277,
    11.244677835993224, 118.97867842152236]
  dwell_time_lyapunov/faulty:
  - [318.27989909318865, 18.939818937027944, -8.77054347290691, 12.11455703187765, 1.1647523350109497, 0.26179350019201636,
    -2.4874935628004287, 6.220970313618416]
  - [18.939818937027944, 385.20887095936206, -13.143031744522087, -0.37849548975053454, 17.511319602001183, -3.0689473296235303,
    -22.444537556342205, -80.73852769959088]
  - [-8.77054347290691, -13.143031744522087, 89.52481093757953, -0.6152292066129503, -0.7028033259044402, 5.124636319916359,
    -5.32247304230316, 40.53599199962066]
  - [12.11455703187765, -0.37849548975053454, -0.6152292066129503, 3.3072490764159843, 0.01829520514727992, -0.13157367277134593,
    -0.4149437126946036, -1.0984337088174498]
  - [1.1647523350109497, 17.511319602001183, -0.7028033259044402, 0.01829520514727992, 4.01893693224519, -0.16335772708808255,
    -1.5037557294257646, -5.876163316740479]
  - [0.26179350019201636, -3.0689473296235303, 5.124636319916359, -0.13157367277134593, -0.16335772708808255, 1.4028227194543803,
    -1.689407232273453, 3.9748434670261985]
  - [-2.4874935628004287, -22.444537556342205, -5.32247304230316, -0.4149437126946036, -1.5037557294257646, -1.689407232273453,
    46.41909637890793, 11.87722154646967]
  - [6.220970313618416, -80.73852769959088, 40.53599199962066, -1.0984337088174498, -5.876163316740479, 3.9748434670261985,
    11.87722154646967, 119.27380489381204]
  average_dwell_time_s: 5.238202576580093
  adt_alpha: 0.44291316269192343
  adt_beta: 2.0
  adt_mu: 3.0
  detection_delay_s: 0.5
  average_dwell_time_lyapunov/healthy:
  - [3285.824368727656, -238.1678391246551, -663.4277330077672, 176.4158137973798, -28.831127414806815, -42.39101316455659,
    -82.95136851499193, 182.61243001766272]
  - [-238.1678391246551, 890.8286986374122, -176.0280110318785, 31.611388320578854, 60.801289420500886, -57.891215026750615,
    -86.61983194117514, -509.750966876151]
  - [-663.4277330077672, -176.0280110318785, 2454.1768764433295, -27.86594333156502, 21.20670772816016, 106.36273153624954,
    -138.8169093725901, 865.2133664916033]
  - [176.4158137973798, 31.611388320578854, -27.86594333156502, 46.94933650929339, -6.143351264058172, -12.647613225189229,
    6.634137069950521, 2.5745718307488636]
  - [-28.831127414806815, 60.801289420500886, 21.20670772816016, -6.143351264058172, 9.411463144589836, -5.259503735709816,
    -15.045422096906593, -18.742449899201944]
  - [-42.39101316455659, -57.891215026750615, 106.36273153624954, -12.647613225189229, -5.259503735709816, 39.683371697442844,
    -56.11746115228054, 55.899129793366214]
  - [-82.95136851499193, -86.61983194117514, -138.8169093725901, 6.634137069950521, -15.045422096906593, -56.11746115228054,
    883.8085357013047, -591.1684955336968]
  - [182.61243001766272, -509.750966876151, 865.2133664916033, 2.5745718307488636, -18.742449899201944, 55.899129793366214,
    -591.1684955336968, 1887.802953863157]
  average_dwell_time_lyapunov/faulty:
  - [2161.3245608435323, 279.6623957453715, -1223.3178185571117, 131.3765580718653, 13.190993170864827, -156.2753964101189,
    -17.16078347309475, -126.39659865692694]
  - [279.6623957453715, 734.4432779054171, -606.7439385621801, 47.70915990343395, 63.922998780564825, -179.31510536606208,
    -123.9232859642185, -107.29641705892631]
  - [-1223.3178185571117, -606.7439385621801, 3495.5731325133765, -77.5893687275774, -9.589979612019729, 293.91336047084735,
    -344.58860911991667, 1116.43380431715]
  - [131.3765580718653, 47.70915990343395, -77.5893687275774, 35.38867623647321, -2.9200975068155777, -18.018087116909953,
    2.571837155111788, 7.6364667851311525]
  - [13.190993170864827, 63.922998780564825, -9.589979612019729, -2.9200975068155777, 10.826224392213401, -17.652750852994675,
    -47.58999266828161, 53.07302454184508]
  - [-156.2753964101189, -179.31510536606208, 293.91336047084735, -18.018087116909953, -17.652750852994675, 85.83820406728083,
    -2.8889664119725222, 12.610466849237374]
  - [-17.16078347309475, -123.9232859642185, -344.58860911991667, 2.571837155111788, -47.58999266828161, -2.8889664119725222,
    856.6392167974125, -1100.7877340671962]
  - [-126.39659865692694, -107.29641705892631, 1116.43380431715, 7.6364667851311525, 53.07302454184508, 12.610466849237374,
    -1100.7877340671962, 2256.614384483971]
settings:
  faulty_motor: 1
  order: 2
  structure: full
  modes:
    healthy:
      weights:
        phi:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 5.0
          omega_BT: 50.0
        theta:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 5.0
          omega_BT: 50.0
        psi:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 5.0
          omega_BT: 50.0
      w2: 0.1
      robust_to: []
    faulty:
      weights:
        phi:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 3.0
          omega_BT: 30.0
        theta:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 3.0
          omega_BT: 30.0
        psi:
          A_S: 0.0003
          A_T: 0.05
          M_S: 2.0
          M_T: 2.0
          omega_BS: 3.0
          omega_BT: 30.0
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
  discretisation:
    method: tustin
    dt_s: 0.004
    prewarp_rad_s: null
  symmetry:
    source: ch6_iloc_inner
    source_motor: 3
    model_error: 0.0
    name: rotation_z_180
    motors: [3, 4, 1, 2]
    rotational:
      phi: [phi, -1]
      theta: [theta, -1]
      psi: [psi, 1]
      p: [p, -1]
      q: [q, -1]
      r: [r, 1]
    shared: [healthy]
    mirrored: [faulty]
  switching_certificates:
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
    dwell_time:
      infeasible_below_s: 0.0
      tolerance_s: 0.001
      steps: 11
      initial_s: 1.0
      max_s: 60.0
      kappa: 10000.0
      margin: !!float '1e-07'
    average_dwell_time:
      alpha: bisected
      alpha_min: 0.3179226555068978
      alpha_max: 0.44525033556457594
      alpha_upper: 0.44525033556457594
      alpha_rtol: 0.01
      bisection_steps: 7
      kappa: 10000.0
      margin: !!float '1e-07'
      grid:
      - mu: 100.0
        beta: 50.0
        alpha: 0.9932768474363539
        average_dwell_time_s: 30.30555749628011
      - mu: 100.0
        beta: 10.0
        alpha: 0.923465897240577
        average_dwell_time_s: 10.901218079291777
      - mu: 100.0
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 100.0
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 100.0
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 30.0
        beta: 50.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 30.0
        beta: 10.0
        alpha: 0.923395201293305
        average_dwell_time_s: 9.598160105115836
      - mu: 30.0
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 30.0
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 30.0
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 10.0
        beta: 50.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 10.0
        beta: 10.0
        alpha: 0.923031967652587
        average_dwell_time_s: 8.411519155252714
      - mu: 10.0
        beta: 2.0
        alpha: 0.44116678690885325
        average_dwell_time_s: 7.986023859897624
      - mu: 10.0
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 10.0
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 3.0
        beta: 50.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 3.0
        beta: 10.0
        alpha: 0.923890050672907
        average_dwell_time_s: 7.1010152227813705
      - mu: 3.0
        beta: 2.0
        alpha: 0.44291316269192343
        average_dwell_time_s: 5.238202576580093
      - mu: 3.0
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 3.0
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.5
        beta: 50.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.5
        beta: 10.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.5
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.5
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.5
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.04
        beta: 50.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.04
        beta: 10.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.04
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.04
        beta: 0.5
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 1.04
        beta: 0.01
        alpha: null
        average_dwell_time_s: null
        why: not better
solver:
  solver: quad_control.synthesis.structured_hinf
  status: stabilised
  healthy:
    solver: quad_control.synthesis.structured_hinf
    method: spectral-abscissa BFGS, H-infinity BFGS (Lewis-Overton weak Wolfe), gradient sampling
    numpy_version: 2.4.6
    scipy_version: 1.17.1
    status: stabilised
    best_start: 1
    polish_iterations: 261
    polish_stop: line search found no decrease
    sampling_iterations: 3
    sampling_stop: iteration limit
    evaluations: 1550
    starts:
    - origin: initial
      stabilised: true
      norm: 1.2542088809228964
      iterations: 100
      evaluations: 461
      stop: iteration limit
    - origin: random
      stabilised: true
      norm: 1.1272612484447329
      iterations: 100
      evaluations: 181
      stop: iteration limit
    - origin: random
      stabilised: true
      norm: 1.154842783260224
      iterations: 100
      evaluations: 232
      stop: iteration limit
  faulty:
    solver: quad_control.synthesis.structured_hinf
    method: spectral-abscissa BFGS, H-infinity BFGS (Lewis-Overton weak Wolfe), gradient sampling
    numpy_version: 2.4.6
    scipy_version: 1.17.1
    status: stabilised
    best_start: 0
    polish_iterations: 95
    polish_stop: line search found no decrease
    sampling_iterations: 3
    sampling_stop: iteration limit
    evaluations: 1220
    starts:
    - origin: initial
      stabilised: true
      norm: 0.9730435475521875
      iterations: 100
      evaluations: 460
      stop: iteration limit
    - origin: random
      stabilised: true
      norm: 0.9793694617340916
      iterations: 100
      evaluations: 182
      stop: iteration limit
    - origin: random
      stabilised: true
      norm: 1.1197688507446222
      iterations: 100
      evaluations: 209
      stop: iteration limit
  switching_certificates:
    dwell_time:
      solver: clarabel
      clarabel_version: 0.11.1
      cvxpy_version: 1.9.3
      tolerances:
        tol_gap_abs: !!float '1e-09'
        tol_gap_rel: !!float '1e-09'
        tol_feas: !!float '1e-09'
        max_iter: 500
      strictness_margin: !!float '1e-07'
      status: optimal
      iterations: 11
    average_dwell_time:
      solver: clarabel
      clarabel_version: 0.11.1
      cvxpy_version: 1.9.3
      tolerances:
        tol_gap_abs: !!float '1e-09'
        tol_gap_rel: !!float '1e-09'
        tol_feas: !!float '1e-09'
        max_iter: 500
      strictness_margin: !!float '1e-07'
      status: optimal
      iterations: 16
provenance:
  quad_control: 0.1.0
  quad_sim: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  control: 0.10.2
  cvxpy: 1.9.3
  clarabel: 0.11.1
  slycot: 0.7.1
