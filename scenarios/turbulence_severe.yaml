# Airspeed model: mean wind 1.9 m/s at 45 deg (about 2 N of drag at hover) with Dryden
# turbulence, MIL-F-8785C low altitude, level severe, at 1 m (clipped to 10 ft). The standard's
# W20 (15 / 30 / 45 kt) is scaled by 1.9 / 7.717 = 0.246, so that light's W20 is the mean wind
# (as the standard defines W20) and moderate and severe keep its ratios 2 and 3: the
# standard's unscaled levels blow the vehicle off its hover (docs/aerodynamics.md).
description: "airspeed wind 1.9 m/s at 45 deg, severe Dryden turbulence"
seed: 1103
wind:
  enabled: true
  model: airspeed
  speed: 1.9
  angle_deg: 45
  turbulence: {level: severe, w20_scale: 0.2462}
# The contact trigger (a 1 N jump of F_obse along body y over the hover mean) can fire on the
# turbulence alone during the hover (at 12.9 s in turbulence_severe), so in all three levels
# calibration starts at a scheduled 21 s, when the tip has reached the wall (the contact
# trigger fires at 19.75 s in gust_45).
separation: {trigger: scheduled, scheduled_time: 21.0}
