# Settings of every design `quad synth` builds (order = build order). Each
# design's build function is registered in quad_control/synthesis/registry.py;
# its gain file is gains/<name>.yaml. Changing a value here and running
# `./quad synth --only <name>` regenerates that file.
designs:
  ch6_outer_pi:
    design:
      inner_bandwidth_rad_s: 3.5   # slowest inner attitude loop the PI must stay below
      separation_ratio: 5.0        # inner / outer bandwidth (6.3.3: "sufficiently smaller")
      damping: 0.7
    discretisation: {method: tustin, dt_s: 0.02, prewarp_rad_s: null}   # outer loop at 50 Hz
