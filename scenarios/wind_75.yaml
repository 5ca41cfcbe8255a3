# Wind of eq. 4.4 blowing at theta = 75 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 75 deg"
seed: 75
wind: {enabled: true, angle_deg: 75}
separation: {method: thesis}  # the thesis-faithful method, explicitly
