format: quadft-gains/2
digest: sha256:f40f531b6cc4eec9c8300fde201bfe5ea97db18968ccdd6d61f639cd6013250f
name: ch6_iloc_inner
kind: switched_output_feedback
description: 'seed 6.3.1 case A: ILOC healthy/faulty inner-loop structured H-infinity controllers'
generated: '2026-12-16'
model:
  name: iloc_rotational
  args:
    faulty_motor: 3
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
      - [-52.04081632224939, 0.0, 0.0, 0.0]
      - [4.310227272372685, -4.310227272372685, 0.0, -4.310227272372685]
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
    - [0.9745389604170711, -5.408959835972476, -14.35351083012136]
    - [0.8357618536816281, -2.294274917311486, 6.0099555173852215]
    c:
    - [-0.029542454356204926, -0.047744355998460615]
    - [-1.7161893117749416, 3.2432877685436123]
    - [0.0, 0.0]
    - [-1.7342114131867474, 3.196797645778898]
    d:
    - [0.30598765718397497, -1.117045324758753, 0.025231839800096387]
    - [-0.6179853847806415, -0.5676408984329928, -5.8734073425854785]
    - [0.0, 0.0, 0.0]
    - [0.5551216685829368, -0.5886076329922999, -5.870628263182457]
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
    - [0.003927473212493761, -0.021534031400737313, -0.05577881817995526]
    - [0.0033240793966865033, -0.009187898447671726, 0.023412166976046644]
    c:
    - [-0.029324471535707528, -0.047986716392484426]
    - [-1.6689331561993732, 3.154732411245873]
    - [0.0, 0.0]
    - [-1.6869221114703064, 3.108309369801477]
    d:
    - [0.30585029056987606, -1.1165079055416907, 0.025496861977758693]
    - [-0.6159650555309529, -0.5640621604952845, -5.7875776393992835]
    - [0.0, 0.0, 0.0]
    - [0.5570293387427456, -0.5846212775423459, -5.7848401514957795]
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
  cross/healthy_plant/faulty_controller/spectral_abscissa: -0.5470617976506763
  cross/faulty_plant/healthy_controller/spectral_abscissa: -2.087432810718893
  cross/faulty_plant/faulty_controller/spectral_abscissa: -0.5470617976506763
  order: 2.0
  dwell_time_s: 0.0009765625
  average_dwell_time_s: 4.612444081857285
  adt_alpha: 0.3417590805206573
  adt_beta: 2.0
  adt_mu: 1.5
  discrete_spectral_radius/healthy: 0.9769172439502407
  discrete_spectral_radius/faulty: 0.9978140447896136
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
  - [303.97158936786195, 10.115385408054474, -8.597440284506096, 11.391422638750837, 1.149665185026021, -0.4907303968232012,
    4.931812412752035, 13.650688317772913]
  - [10.115385408054474, 381.64289174050094, 24.43698371207596, 0.8611259622126516, 15.286641119864138, 3.3533516761299778,
    11.599195407017232, 44.107961088913974]
  - [-8.597440284506096, 24.43698371207596, 89.70158650197737, -0.5267736632718117, 1.3682323512474501, 5.240946631061185,
    -4.183627680064479, 37.616186607899515]
  - [11.391422638750837, 0.8611259622126516, -0.5267736632718117, 3.1747504095647003, 0.23492188190651142, -0.13928107947190957,
    -0.2712108482547639, -0.9799703878085464]
  - [1.149665185026021, 15.286641119864138, 1.3682323512474501, 0.23492188190651142, 3.463392660360843, 0.32844778086489673,
    1.6458155300979065, 6.076643058780436]
  - [-0.4907303968232012, 3.3533516761299778, 5.240946631061185, -0.13928107947190957, 0.32844778086489673, 1.4282737670058236,
    -1.614968223615771, 3.983169036651109]
  - [4.931812412752035, 11.599195407017232, -4.183627680064479, -0.2712108482547639, 1.6458155300979065, -1.614968223615771,
    43.398038793752384, 9.535710457558377]
  - [13.650688317772913, 44.107961088913974, 37.616186607899515, -0.9799703878085464, 6.076643058780436, 3.983169036651109,
    9.535710457558377, 115.04966792611353]
  dwell_time_lyapunov/faulty:
  - [304.127765325639, 10.360957114820295, -8.62250210475003, 11.415331291865915, 1.1937503313007487, -0.4895581827012934,
    5.00700566069912, 13.881599453470086]
  - [10.360957114820295, 382.240198091305, 24.485868411910527, 0.8684854908465022, 15.347738771336015, 3.3579477523910195,
    11.852298857586222, 44.20275034550307]
  - [-8.62250210475003, 24.485868411910527, 89.50153445769506, -0.5267961864854604, 1.3641215410444376, 5.220471918822397,
    -3.486029846177981, 37.05326792462047]
  - [11.415331291865915, 0.8684854908465022, -0.5267961864854604, 3.175243416138797, 0.2341213437035751, -0.13917689934501465,
    -0.2580361763977814, -0.932505656137818]
  - [1.1937503313007487, 15.347738771336015, 1.3641215410444376, 0.2341213437035751, 3.4640545326563235, 0.32830622334713816,
    1.6491910408926178, 6.042893893257865]
  - [-0.4895581827012934, 3.3579477523910195, 5.220471918822397, -0.13917689934501465, 0.32830622334713816, 1.4267232675713055,
    -1.5531867515546212, 3.9303078476705577]
  - [5.00700566069912, 11.852298857586222, -3.486029846177981, -0.2580361763977814, 1.6491910408926178, -1.5531867515546212,
    43.520307616200704, 10.01307309643673]
  - [13.881599453470086, 44.20275034550307, 37.05326792462047, -0.932505656137818, 6.042893893257865, 3.9303078476705577,
    10.01307309643673, 114.98158301927202]
  average_dwell_time_s: 4.612444081857285
  adt_alpha: 0.3417590805206573
  adt_beta: 2.0
  adt_mu: 1.5
  detection_delay_s: 0.5
  average_dwell_time_lyapunov/healthy:
  - [1591.4021476961482, 3.313942858686853, -701.4741948320324, 87.87336337078158, 30.169799856528353, -15.053954716723457,
    103.50958237003736, -155.1879081773962]
  - [3.313942858686853, 393.88430108724117, 274.3482906885828, -21.738357123139423, 27.780764376294627, 63.82351442118972,
    4.587548992358248, 281.31393954588367]
  - [-701.4741948320324, 274.3482906885828, 2010.654204535881, -47.1799353737762, -13.511728920342494, 81.17985230498364,
    -85.75102890608835, 710.8650786686103]
  - [87.87336337078158, -21.738357123139423, -47.1799353737762, 25.821537215684714, 2.924443683476633, -10.831237037678424,
    18.51971588408461, -20.629981843964696]
  - [30.169799856528353, 27.780764376294627, -13.511728920342494, 2.924443683476633, 5.234305107707267, 6.68994768494023,
    10.978901648038153, 5.395146282148145]
  - [-15.053954716723457, 63.82351442118972, 81.17985230498364, -10.831237037678424, 6.68994768494023, 37.099946200782966,
    -41.75414060072978, 62.102400919429066]
  - [103.50958237003736, 4.587548992358248, -85.75102890608835, 18.51971588408461, 10.978901648038153, -41.75414060072978,
    670.4005806043324, -645.71081512945]
  - [-155.1879081773962, 281.31393954588367, 710.8650786686103, -20.629981843964696, 5.395146282148145, 62.102400919429066,
    -645.71081512945, 1344.0993492459702]
  average_dwell_time_lyapunov/faulty:
  - [1527.1040093095403, -16.856690282884752, -909.6147147062466, 80.064253614721, 31.354351189159395, -16.895682486350044,
    139.493498212058, -235.44241929469752]
  - [-16.856690282884752, 445.0770991997044, 309.6689449588585, -23.28771866081258, 34.085393691324754, 96.73614459314382,
    20.72569586626992, 257.58011422340013]
  - [-909.6147147062466, 309.6689449588585, 2332.917064164108, -55.64705995797848, -11.702441888756477, 144.43165306265269,
    -186.57852607074548, 767.8899000013515]
  - [80.064253614721, -23.28771866081258, -55.64705995797848, 25.4239075115733, 2.9807887853877153, -11.496117773371987, 20.52147346547559,
    -25.312890900526245]
  - [31.354351189159395, 34.085393691324754, -11.702441888756477, 2.9807887853877153, 6.313390729363229, 9.345695725918665,
    21.954046278089486, -10.12589163077281]
  - [-16.895682486350044, 96.73614459314382, 144.43165306265269, -11.496117773371987, 9.345695725918665, 49.23499720114733,
    -24.723561726566476, 63.93561360551516]
  - [139.493498212058, 20.72569586626992, -186.57852607074548, 20.52147346547559, 21.954046278089486, -24.723561726566476,
    582.5935772658655, -633.177039775318]
  - [-235.44241929469752, 257.58011422340013, 767.8899000013515, -25.312890900526245, -10.12589163077281, 63.93561360551516,
    -633.177039775318, 1272.0840120699686]
settings:
  faulty_motor: 3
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
      alpha_min: 0.3125718569231388
      alpha_max: 0.47009434407776035
      alpha_upper: 0.3439452862480269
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
        alpha: 0.8452780617507926
        average_dwell_time_s: 11.863326011434943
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
        alpha: 0.8452133514745794
        average_dwell_time_s: 10.43973576849588
      - mu: 30.0
        beta: 2.0
        alpha: 0.4736969492967964
        average_dwell_time_s: 9.791166827643153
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
        alpha: 0.8484514851500379
        average_dwell_time_s: 9.106956580083866
      - mu: 10.0
        beta: 2.0
        alpha: 0.47367472688620704
        average_dwell_time_s: 7.472263677026282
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
        alpha: null
        average_dwell_time_s: null
        why: not better
      - mu: 3.0
        beta: 2.0
        alpha: 0.46672602275674996
        average_dwell_time_s: 4.996454421530878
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
        alpha: 0.3417590805206573
        average_dwell_time_s: 4.612444081857285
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
  discretisation:
    method: tustin
    dt_s: 0.004
    prewarp_rad_s: null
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
