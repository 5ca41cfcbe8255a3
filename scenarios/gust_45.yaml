# Airspeed model: mean wind 1.9 m/s at 45 deg (about 2 N of drag at hover, as eq. 4.4's A),
# plus one 1-cosine gust of 3 m/s along the mean wind during the interaction (state-3):
# it builds up over 1.5 s from t = 42 s, holds 1 s and decays over 1.5 s.
description: "airspeed wind 1.9 m/s at 45 deg with a 3 m/s 1-cosine gust in the interaction"
seed: 1045
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  gusts: [{start: 42.0, length: 1.5, hold: 1.0, peak: [2.1213, 2.1213, 0.0]}]
