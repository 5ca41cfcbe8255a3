# gust_45 with the identification pattern flown in the hover (trajectory.ident_pattern's
# defaults): one period of amplitude * g(2 pi 0.2 Hz tau), amplitude 0.6 m along x and 0.3 m
# along z, from 1 s into the hover (9-14 s), peak set-point speed 1.30 m/s; the separation's
# hover window starts 1 s after it (15 s). What it buys: docs/methods.md.
description: "gust_45 with an identification pattern in the hover"
seed: 1045
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  gusts: [{start: 42.0, length: 1.5, hold: 1.0, peak: [2.1213, 2.1213, 0.0]}]
trajectory:
  ident_pattern: {enabled: true}
