# Wind of eq. 4.4 blowing at theta = 0 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 0 deg"
seed: 0
wind: {enabled: true, angle_deg: 0}
separation: {method: thesis}  # the thesis-faithful method, explicitly
