# No wind, exact model (thesis §4.1.4 "No disturbance").
description: "no wind, exact model"
seed: 0
separation: {method: thesis}  # the thesis-faithful method, explicitly
