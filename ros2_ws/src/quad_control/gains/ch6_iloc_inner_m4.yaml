format: quadft-gains/2
digest: sha256:235d76670eea688e826ff2af0f762c5d57d2126cb9bcf2c741b296f1fe592984
name: ch6_iloc_inner_m4
kind: switched_output_feedback
description: 'seed 6.3.1 case A: ILOC healthy/faulty inner-loop structured H-infinity controllers [motor 4: faulty controller
  the reflection_x_eq_minus_y image of ch6_iloc_inner''s, healthy controller shared]'
generated: '2026-12-16'
model:
  name: iloc_rotational
  args:
    faulty_motor: 4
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
      - [0.0, -52.04081632224939, 0.0, 0.0]
      - [-52.04081632224939, 0.0, 52.04081632224939, 0.0]
      - [4.310227272372685, -4.310227272372685, 4.310227272372685, 0.0]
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
    - [-5.408959835972476, 0.9745389604170711, 14.35351083012136]
    - [-2.294274917311486, 0.8357618536816281, -6.0099555173852215]
    c:
    - [-1.7161893117749416, 3.2432877685436123]
    - [-0.029542454356204926, -0.047744355998460615]
    - [-1.7342114131867474, 3.196797645778898]
    - [0.0, 0.0]
    d:
    - [-0.5676408984329928, -0.6179853847806415, 5.8734073425854785]
    - [-1.117045324758753, 0.30598765718397497, -0.025231839800096387]
    - [-0.5886076329922999, 0.5551216685829368, 5.870628263182457]
    - [0.0, 0.0, 0.0]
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
    - [-0.021534031400737313, 0.003927473212493761, 0.05577881817995526]
    - [-0.009187898447671726, 0.0033240793966865033, -0.023412166976046644]
    c:
    - [-1.6689331561993732, 3.154732411245873]
    - [-0.029324471535707528, -0.047986716392484426]
    - [-1.6869221114703064, 3.108309369801477]
    - [0.0, 0.0]
    d:
    - [-0.5640621604952845, -0.6159650555309529, 5.7875776393992835]
    - [-1.1165079055416907, 0.30585029056987606, -0.025496861977758693]
    - [-0.5846212775423459, 0.5570293387427456, 5.7848401514957795]
    - [0.0, 0.0, 0.0]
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
  cross/healthy_plant/faulty_controller/spectral_abscissa: -0.5470617976506748
  cross/faulty_plant/healthy_controller/spectral_abscissa: -2.527754135338394
  cross/faulty_plant/faulty_controller/spectral_abscissa: -0.5470617976506748
  order: 2.0
  dwell_time_s: 0.0009765625
  average_dwell_time_s: 8.198877797198262
  adt_alpha: 0.7021107816616202
  adt_beta: 10.0
  adt_mu: 1.5
  discrete_spectral_radius/healthy: 0.9769172439502407
  discrete_spectral_radius/faulty: 0.9978140447896127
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
  - [305.2709255243833, 17.580165846501334, -22.031838800791594, 14.129322111616263, -0.9847240417568711, 0.3693107532827393,
    14.063026203654546, 65.57855471217444]
  - [17.580165846501334, 295.119746200082, 16.134108104461998, 2.3529506165914684, 10.091146872722904, -0.07365589901123172,
    1.5931774062753046, -9.07995755496773]
  - [-22.031838800791594, 16.134108104461998, 132.51389336913996, -0.6424926779869019, 0.2468095066488562, -0.02139040269245562,
    17.74073399910694, -29.75478682053091]
  - [14.129322111616263, 2.3529506165914684, -0.6424926779869019, 3.1442488347273754, 0.08807556466068367, -0.24326822186082853,
    1.5834838663180184, 3.931981502365724]
  - [-0.9847240417568711, 10.091146872722904, 0.2468095066488562, 0.08807556466068367, 2.593277049844673, 0.2183064563844075,
    -0.10705992148998451, 0.7719800836236336]
  - [0.3693107532827393, -0.07365589901123172, -0.02139040269245562, -0.24326822186082853, 0.2183064563844075, 2.6171361938689515,
    -7.054609020058818, 5.878467824991106]
  - [14.063026203654546, 1.5931774062753046, 17.74073399910694, 1.5834838663180184, -0.10705992148998451, -7.054609020058818,
    48.42840742778185, 1.4129096387713338]
  - [65.57855471217444, -9.07995755496773, -29.75478682053091, 3.931981502365724, 0.7719800836236336, 5.878467824991106, 1.4129096387713338,
    104.55176336155833]
  dwell_time_lyapunov/faulty:
  - [305.72906020083934, 17.716487794022328, -22.022416868208186, 14.172390797069868, -0.9712866546965584, 0.35761991161961515,
    14.368611811080937, 66.18537556489443]
  - [17.716487794022328, 295.42103439874285, 16.11831577682926, 2.3816076940804556, 10.131968783237138, -0.07059410250319922,
    1.523674521735926, -9.179268072739989]
  - [-22.022416868208186, 16.11831577682926, 132.3721564604621, -0.6525178683130614, 0.2543975776705818, 0.04454358655888937,
    17.5727838529186, -29.53008685092217]
  - [14.172390797069868, 2.3816076940804556, -0.6525178683130614, 3.1437596577154365, 0.08687392859700516, -0.24305130095505983,
    1.607564604945338, 4.01136023071047]
  - [-0.9712866546965584, 10.131968783237138, 0.2543975776705818, 0.08687392859700516, 2.5933984604592495, 0.21804792388239128,
    -0.1184663850624511, 0.7261199879711502]
  - [0.35761991161961515, -0.07059410250319922, 0.04454358655888937, -0.24305130095505983, 0.21804792388239128, 2.6171674474473887,
    -6.991683927944206, 5.823800235009814]
  - [14.368611811080937, 1.523674521735926, 17.5727838529186, 1.607564604945338, -0.1184663850624511, -6.991683927944206,
    48.3077761537079, 1.9566925672480382]
  - [66.18537556489443, -9.179268072739989, -29.53008685092217, 4.01136023071047, 0.7261199879711502, 5.823800235009814, 1.9566925672480382,
    104.92743045656965]
  average_dwell_time_s: 8.198877797198262
  adt_alpha: 0.7021107816616202
  adt_beta: 10.0
  adt_mu: 1.5
  detection_delay_s: 0.5
  average_dwell_time_lyapunov/healthy:
  - [705.2199779597131, 577.4952056013226, -386.1359395077369, 47.38352949050029, 16.235886967441342, -4.198285599881132,
    -130.28594533428324, 621.1078747183678]
  - [577.4952056013226, 3854.3924469295953, 1137.9561587356561, 14.535834002572638, 98.29491503847582, -26.882270447965904,
    312.4406470136476, -297.5637780431318]
  - [-386.1359395077369, 1137.9561587356561, 1866.7273675823667, -17.637109264941547, 52.825831318922404, -13.310338500491593,
    663.4200762062791, -911.0909549867856]
  - [47.38352949050029, 14.535834002572638, -17.637109264941547, 7.958832767092836, 5.558272317836559, -8.080877540160062,
    -0.4638009929009795, 37.56569867339462]
  - [16.235886967441342, 98.29491503847582, 52.825831318922404, 5.558272317836559, 35.881797471222576, 11.952348539384312,
    4.147922213651638, 19.548248439334227]
  - [-4.198285599881132, -26.882270447965904, -13.310338500491593, -8.080877540160062, 11.952348539384312, 60.37165141812016,
    -103.11257792843723, 163.4110901399786]
  - [-130.28594533428324, 312.4406470136476, 663.4200762062791, -0.4638009929009795, 4.147922213651638, -103.11257792843723,
    793.946125051716, -833.064529174088]
  - [621.1078747183678, -297.5637780431318, -911.0909549867856, 37.56569867339462, 19.548248439334227, 163.4110901399786,
    -833.064529174088, 1749.4014209664394]
  average_dwell_time_lyapunov/faulty:
  - [759.3926637587388, 393.7121362817073, -711.9487244555864, 51.79464955676716, 0.8796890997806518, -11.83265559072776,
    -260.31225091200116, 819.2428157710573]
  - [393.7121362817073, 3945.125208782503, 1195.8687381046047, 7.208989705610463, 118.3123351941413, -11.527126709694427,
    263.81304971658983, -366.01985434542314]
  - [-711.9487244555864, 1195.8687381046047, 2574.2862871778966, -39.77680834844155, 62.21170408806551, 15.252655439255259,
    864.723239142886, -1302.9239448520177]
  - [51.79464955676716, 7.208989705610463, -39.77680834844155, 8.697357293101359, 5.245356109327357, -10.20166595682727, -12.751821084247114,
    52.39731691446541]
  - [0.8796890997806518, 118.3123351941413, 62.21170408806551, 5.245356109327357, 37.65134703349137, 11.064081230497207, 4.470619238674858,
    0.3409560980206655]
  - [-11.83265559072776, -11.527126709694427, 15.252655439255259, -10.20166595682727, 11.064081230497207, 66.38300033644585,
    -78.67519957500107, 147.93783122746336]
  - [-260.31225091200116, 263.81304971658983, 864.723239142886, -12.751821084247114, 4.470619238674858, -78.67519957500107,
    714.6353033745919, -899.6685149149536]
  - [819.2428157710573, -366.01985434542314, -1302.9239448520177, 52.39731691446541, 0.3409560980206655, 147.93783122746336,
    -899.6685149149536, 1982.0231777552724]
settings:
  faulty_motor: 4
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
    name: reflection_x_eq_minus_y
    motors: [2, 1, 4, 3]
    rotational:
      phi: [theta, 1]
      theta: [phi, 1]
      psi: [psi, -1]
      p: [q, 1]
      q: [p, 1]
      r: [r, -1]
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
      alpha_min: 0.7021107816616202
      alpha_max: 0.7968475075675321
      alpha_upper: 0.7076870372348016
      alpha_rtol: 0.01
      bisection_steps: 5
      kappa: 10000.0
      margin: !!float '1e-07'
      grid:
      - mu: 100.0
        beta: 50.0
        alpha: 0.9932768474363539
        average_dwell_time_s: 30.30555749628011
      - mu: 100.0
        beta: 10.0
        alpha: 0.7945197775938379
        average_dwell_time_s: 12.589277645267503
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
        alpha: 0.7944589531189208
        average_dwell_time_s: 11.074740644158362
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
        alpha: 0.7941464388048566
        average_dwell_time_s: 9.695514499799312
      - mu: 10.0
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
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
        alpha: 0.7921430173742317
        average_dwell_time_s: 8.198877797198262
      - mu: 3.0
        beta: 2.0
        alpha: null
        average_dwell_time_s: null
        why: not better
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
        alpha: 0.7021107816616202
        average_dwell_time_s: 8.198877797198262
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
      iterations: 10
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
      iterations: 14
provenance:
  quad_control: 0.1.0
  quad_sim: 0.1.0
  numpy: 2.4.6
  scipy: 1.17.1
  control: 0.10.2
  cvxpy: 1.9.3
  clarabel: 0.11.1
  slycot: 0.7.1
