# More disturbance sources than force channels (thesis §5.2, §6.2): wind at 45 deg, an elastic
# tether to a ground anchor with a swaying tension, and the 45 vs 47 deg modeling error, on top
# of the contact's normal force and friction.
description: "tether, wind at 45 deg and modeling error: more sources than channels"
seed: 245
model_tilt_deg: 47.0
wind: {enabled: true, angle_deg: 45}
tether: {enabled: true}
separation: {method: thesis}  # the thesis-faithful method, explicitly
