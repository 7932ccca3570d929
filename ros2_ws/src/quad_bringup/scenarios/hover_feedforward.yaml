# Open-loop comparison: the plant at hover with the feed-forward m g / 4 per rotor,
# sensor noise of the seed (6.6), and motor 3 losing 20 % of its effectiveness at 4 s.
# Nothing corrects it, so the vehicle pitches away.
name: hover_feedforward
description: open-loop hover, motor 3 at 80 % from t = 4 s (no feedback)
duration_s: 6.0
seed: 1
mode: lockstep
control_rate_hz: 250
physics_rate_hz: 1000
controller: feedforward
faults:
  - type: loss_of_effectiveness
    motor: 3
    profile: {steps: {initial: 1.0, steps: [[4.0, 0.8]]}}
