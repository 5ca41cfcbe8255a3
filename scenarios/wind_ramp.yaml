# Airspeed model: mean wind at 45 deg, 1.9 m/s (about 2 N of drag at hover) until the
# interaction starts, then rising linearly to 3.0 m/s (about 3.3 N) over its 30 s.
description: "airspeed wind at 45 deg rising from 1.9 to 3.0 m/s through the interaction"
seed: 1200
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  schedule: [{time: 37.0, duration: 30.0, speed: 3.0, angle_deg: 45.0}]
