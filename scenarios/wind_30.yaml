# Wind of eq. 4.4 blowing at theta = 30 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 30 deg"
seed: 30
wind: {enabled: true, angle_deg: 30}
separation: {method: thesis}  # the thesis-faithful method, explicitly
