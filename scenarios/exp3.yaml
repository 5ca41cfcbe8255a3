# Thesis Table 5.1, exp3: push against the plate with the screen (a whiteboard) behind it:
# the wall's air (suction, thrust change) and the rotors' wash it reflects.
description: "experiment 3: push with the screen (cable, inner loop)"
seed: 503
wall_air: {enabled: true, reflection: 1.0}  # the whole impinging wake runs along the screen
trajectory: {kind: experiment, approach_duration: 6.0, square_duration: 0.0}
tether: {enabled: true}  # the dangling power cable (§5.1.5)
inner_loop: {enabled: true}  # the Pixhawk torque loop the observer omits (§5.1.5)
# The thesis marks the calibration's start by hand at the first collision (§5.2.2): scheduled
# at 20.5 s, just before the tip meets the plate (20.9 s); the interaction from 39 s.
separation: {method: thesis, trigger: scheduled, scheduled_time: 20.5, calibration_duration: 18.5}
