format: quadft-gains/2
digest: sha256:70903cb748b2c2caa931b069cf3d2568b6809344ce3f87eecb6df88439a39e22
name: ch6_iloc_inner_m2
kind: switched_output_feedback
description: 'seed 6.3.1 case A: ILOC healthy/faulty inner-loop structured H-infinity controllers [motor 2: faulty controller
  the reflection_x_eq_y image of ch6_iloc_inner''s, healthy controller shared]'
generated: '2026-12-16'
model:
  name: iloc_rotational
  args:
    faulty_motor: 2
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
      - [0.0, 0.0, 0.0, 52.04081632224939]
      - [-52.04081632224939, 0.0, 52.04081632224939, 0.0]
      - [4.310227272372685, 0.0, 4.310227272372685, -4.310227272372685]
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
    - [5.408959835972476, -0.9745389604170711, 14.35351083012136]
    - [2.294274917311486, -0.8357618536816281, -6.0099555173852215]
    c:
    - [-1.7342114131867474, 3.196797645778898]
    - [0.0, 0.0]
    - [-1.7161893117749416, 3.2432877685436123]
    - [-0.029542454356204926, -0.047744355998460615]
    d:
    - [0.5886076329922999, -0.5551216685829368, 5.870628263182457]
    - [0.0, 0.0, 0.0]
    - [0.5676408984329928, 0.6179853847806415, 5.8734073425854785]
    - [1.117045324758753, -0.30598765718397497, -0.025231839800096387]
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
    - [0.021534031400737313, -0.003927473212493761, 0.05577881817995526]
    - [0.009187898447671726, -0.0033240793966865033, -0.023412166976046644]
    c:
    - [-1.6869221114703064, 3.108309369801477]
    - [0.0, 0.0]
    - [-1.6689331561993732, 3.154732411245873]
    - [-0.029324471535707528, -0.047986716392484426]
    d:
    - [0.5846212775423459, -0.5570293387427456, 5.7848401514957795]
    - [0.0, 0.0, 0.0]
    - [0.5640621604952845, 0.6159650555309529, 5.7875776393992835]
    - [1.1165079055416907, -0.30585029056987606, -0.025496861977758693]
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
  cross/healthy_plant/faulty_controller/spectral_abscissa: -0.5470617976506778
  cross/faulty_plant/healthy_controller/spectral_abscissa: -0.7377143860911686
  cross/faulty_plant/faulty_controller/spectral_abscissa: -0.5470617976506778
  order: 2.0
  dwell_time_s: 0.0009765625
  average_dwell_time_s: 6.022214344038621
  adt_alpha: 0.3800309364908333
  adt_beta: 2.0
  adt_mu: 3.0
  discrete_spectral_radius/healthy: 0.9769172439502407
  discrete_spectral_radius/faulty: 0.9978140447896158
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
  - [318.6602886882864, 6.43213660008602, -14.317493115783323, 13.130789425492312, -0.492990113728075, -1.5905105944132665,
    -14.087886073773017, -48.84451619409479]
  - [6.43213660008602, 295.1607130732793, 16.026523505197392, 2.0328392560909605, 9.982319560449215, 0.1002566202753792, -3.7895215436118175,
    -18.459355195785257]
  - [-14.317493115783323, 16.026523505197392, 128.03389847313798, 0.269782736151515, 0.24466976170099689, -0.28502413407486554,
    19.2033102980805, -27.0474892073832]
  - [13.130789425492312, 2.0328392560909605, 0.269782736151515, 2.7982704496266035, 0.17119896103965784, -0.3226439741976317,
    -1.494312127933468, -6.598116848104618]
  - [-0.492990113728075, 9.982319560449215, 0.24466976170099689, 0.17119896103965784, 2.61305292059048, 0.1790580010548987,
    -0.12956420618930922, 0.5333588487091568]
  - [-1.5905105944132665, 0.1002566202753792, -0.28502413407486554, -0.3226439741976317, 0.1790580010548987, 2.564850723315179,
    -6.822262097039832, 5.987006859978599]
  - [-14.087886073773017, -3.7895215436118175, 19.2033102980805, -1.494312127933468, -0.12956420618930922, -6.822262097039832,
    48.64826832481106, 4.284751990342742]
  - [-48.84451619409479, -18.459355195785257, -27.0474892073832, -6.598116848104618, 0.5333588487091568, 5.987006859978599,
    4.284751990342742, 109.44281336179144]
  dwell_time_lyapunov/faulty:
  - [319.02450830104834, 6.627952018443295, -14.342739938933931, 13.165789153157123, -0.4716097247363829, -1.5844152559857712,
    -14.199770222224693, -48.99310508019276]
  - [6.627952018443295, 295.4314297889921, 16.0249925401513, 2.0581785751672923, 10.025176767671903, 0.09815238863518037,
    -3.8299644672624944, -18.601375950301247]
  - [-14.342739938933931, 16.0249925401513, 127.88129884372623, 0.2615449125279426, 0.25088357990862226, -0.2209679826306997,
    19.04992243250869, -26.78681588237394]
  - [13.165789153157123, 2.0581785751672923, 0.2615449125279426, 2.7988029696165824, 0.16990053584371392, -0.32230440234231245,
    -1.4884294476997735, -6.566688274141298]
  - [-0.4716097247363829, 10.025176767671903, 0.25088357990862226, 0.16990053584371392, 2.612483438587429, 0.1788062509123925,
    -0.1388482880369478, 0.49674556668797]
  - [-1.5844152559857712, 0.09815238863518037, -0.2209679826306997, -0.32230440234231245, 0.1788062509123925, 2.566290791135062,
    -6.760317963516359, 5.938204752066639]
  - [-14.199770222224693, -3.8299644672624944, 19.04992243250869, -1.4884294476997735, -0.1388482880369478, -6.760317963516359,
    48.49307067141429, 4.710799649536061]
  - [-48.99310508019276, -18.601375950301247, -26.78681588237394, -6.566688274141298, 0.49674556668797, 5.938204752066639,
    4.710799649536061, 109.51334711472809]
  average_dwell_time_s: 6.022214344038621
  adt_alpha: 0.3800309364908333
  adt_beta: 2.0
  adt_mu: 3.0
  detection_delay_s: 0.5
  average_dwell_time_lyapunov/healthy:
  - [585.606168496363, -266.74024007845384, 203.55404719954066, 36.389340520882044, -8.627265303333836, -10.665371741930652,
    82.89041364988145, -550.0499087494289]
  - [-266.74024007845384, 6866.988164426791, 1600.217745788008, 15.171816489327492, 224.73787550739087, 82.99958079923489,
    -50.4438679874833, -446.92049837589457]
  - [203.55404719954066, 1600.217745788008, 2182.4369390686256, -6.469506537348143, 36.74830495472697, 18.831949955120148,
    588.2210398642535, -664.474693407201]
  - [36.389340520882044, 15.171816489327492, -6.469506537348143, 6.574579240567306, -1.7968511687662168, 5.942765036936081,
    -8.153205166835573, -24.340380353170705]
  - [-8.627265303333836, 224.73787550739087, 36.74830495472697, -1.7968511687662168, 61.41693731235501, 20.34461812988262,
    -24.93853497266459, 35.11184391350183]
  - [-10.665371741930652, 82.99958079923489, 18.831949955120148, 5.942765036936081, 20.34461812988262, 71.9655768003611, -147.61341365694454,
    229.98362511602465]
  - [82.89041364988145, -50.4438679874833, 588.2210398642535, -8.153205166835573, -24.93853497266459, -147.61341365694454,
    1015.4596504279745, -832.7568164905215]
  - [-550.0499087494289, -446.92049837589457, -664.474693407201, -24.340380353170705, 35.11184391350183, 229.98362511602465,
    -832.7568164905215, 1889.913003119947]
  average_dwell_time_lyapunov/faulty:
  - [810.6457395020325, -434.55590566279955, 1312.9397604622043, 58.01853048377557, -16.472032265557377, 54.89327361705329,
    435.9021741193943, -868.1334594028342]
  - [-434.55590566279955, 6149.89334747752, 1068.3700479075621, 17.313939929604047, 207.64632567055142, 175.97195289242686,
    -207.97507349682778, -5.945303979962242]
  - [1312.9397604622043, 1068.3700479075621, 4006.1881012157532, 97.69885129885584, 7.034498635329879, 201.02765981940652,
    1063.9961811978042, -1623.840347082315]
  - [58.01853048377557, 17.313939929604047, 97.69885129885584, 7.544627280328996, -1.588230285530433, 12.070753811968357,
    30.19488028711445, -61.59786918779422]
  - [-16.472032265557377, 207.64632567055142, 7.034498635329879, -1.588230285530433, 58.1716942954351, 25.045568867284132,
    -33.48219673267615, 47.77732390258477]
  - [54.89327361705329, 175.97195289242686, 201.02765981940652, 12.070753811968357, 25.045568867284132, 96.45419414050001,
    -97.43061130816366, 206.6494038232509]
  - [435.9021741193943, -207.97507349682778, 1063.9961811978042, 30.19488028711445, -33.48219673267615, -97.43061130816366,
    875.2741573565148, -1252.2330576487786]
  - [-868.1334594028342, -5.945303979962242, -1623.840347082315, -61.59786918779422, 47.77732390258477, 206.6494038232509,
    -1252.2330576487786, 2493.4299823894294]
settings:
  faulty_motor: 2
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
    name: reflection_x_eq_y
    motors: [4, 3, 2, 1]
    rotational:
      phi: [theta, -1]
      theta: [phi, -1]
      psi: [psi, -1]
      p: [q, -1]
      q: [p, -1]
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
      alpha_min: 0.32823844065732666
      alpha_max: 0.4324766239631915
      alpha_upper: 0.38332033965445544
      alpha_rtol: 0.01
      bisection_steps: 6
      kappa: 10000.0
      margin: !!float '1e-07'
      grid:
      - mu: 100.0
        beta: 50.0
        alpha: 0.9932768474363539
        average_dwell_time_s: 30.30555749628011
      - mu: 100.0
        beta: 10.0
        alpha: 0.9567299460189187
        average_dwell_time_s: 10.539583506251153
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
        alpha: 0.9566567035418336
        average_dwell_time_s: 9.28183088098204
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
        alpha: 0.956280385907891
        average_dwell_time_s: 8.136447636705405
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
        alpha: 0.9538679434096318
        average_dwell_time_s: 6.893560377832201
      - mu: 3.0
        beta: 2.0
        alpha: 0.3800309364908333
        average_dwell_time_s: 6.022214344038621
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
