# Thesis Table 5.1, exp5: push and slide along the plate in one axis (x), fan and screen.
description: "experiment 5: push and slide along x with the fan and the screen (cable, inner loop)"
seed: 505
fan: {enabled: true}
wall_air: {enabled: true, reflection: 1.0}  # the whole impinging wake runs along the screen
trajectory: {kind: experiment, approach_duration: 6.0, square_duration: 0.0, slide_amplitude: 0.3}
tether: {enabled: true}  # the dangling power cable (§5.1.5)
inner_loop: {enabled: true}  # the Pixhawk torque loop the observer omits (§5.1.5)
# The thesis marks the calibration's start by hand at the first collision (§5.2.2): scheduled
# at 20.5 s, just before the tip meets the plate (20.9 s); the interaction from 39 s.
separation: {method: thesis, trigger: scheduled, scheduled_time: 20.5, calibration_duration: 18.5}
