# Airspeed model: mean wind 1.9 m/s at 45 deg (about 2 N of drag at hover) with Dryden
# turbulence, MIL-F-8785C low altitude, level light (W20 of the standard), at 1 m (clipped to
# 10 ft): see docs/aerodynamics.md for the intensities and length scales.
description: "airspeed wind 1.9 m/s at 45 deg, light Dryden turbulence"
seed: 1101
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  turbulence: {level: light}
# The contact trigger (a 1 N jump of F_obse along body y over the hover mean) fires on the
# turbulence alone during the hover, so calibration starts at the scheduled time instead:
# 21 s, when the tip has reached the wall (the contact trigger fires at 19.75 s in gust_45).
separation: {trigger: scheduled, scheduled_time: 21.0}
