# Modeling error plus wind along world +y (thesis §4.2.1, "wind added in Y-axis").
description: "modeling error and wind at 90 deg"
seed: 190
model_tilt_deg: 47.0
wind: {enabled: true, angle_deg: 90}
separation: {method: thesis}  # the thesis-faithful method, explicitly
