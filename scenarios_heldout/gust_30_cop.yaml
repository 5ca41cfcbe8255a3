# Held-out (issue 11): airspeed wind 2.2 m/s at 30 deg, a 2.5 m/s 1-cosine gust later in the
# interaction (t = 48 s) and the plant's centre of pressure 3 cm off the nominal (0, 0.1, 0) m
# in x and z (the separation methods keep the nominal).
description: "held-out: airspeed 2.2 m/s at 30 deg, late gust, centre of pressure off by 3 cm"
seed: 3030
wind:
  enabled: true
  model: airspeed
  speed: 2.2
  angle_deg: 30
  gusts: [{start: 48.0, length: 1.0, hold: 1.5, peak: [2.165, 1.25, 0.0]}]
aero: {p_BCp: [0.03, 0.1, 0.03]}
separation: {method: hover_baseline}
