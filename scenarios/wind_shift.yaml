# Airspeed model: mean wind 1.9 m/s at 45 deg (about 2 N of drag at hover) that turns by
# 45 deg, to 90 deg (into the wall), after the calibration: a 2 s ramp from t = 40 s.
description: "airspeed wind 1.9 m/s turning from 45 to 90 deg after the calibration"
seed: 1090
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  schedule: [{time: 40.0, duration: 2.0, speed: 1.9, angle_deg: 90.0}]
