# Wind of eq. 4.4 blowing at theta = 15 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 15 deg"
seed: 15
wind: {enabled: true, angle_deg: 15}
separation: {method: thesis}  # the thesis-faithful method, explicitly
