# Plant rotors tilted 45 deg; controller and observer believe 47 deg (thesis §4.1.5).
description: "modeling error: tilt 45 deg in the plant, 47 deg in the model"
seed: 100
model_tilt_deg: 47.0
separation: {method: thesis}  # the thesis-faithful method, explicitly
