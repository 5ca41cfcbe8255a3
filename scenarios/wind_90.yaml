# Wind of eq. 4.4 blowing at theta = 90 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 90 deg"
seed: 90
wind: {enabled: true, angle_deg: 90}
separation: {method: thesis}  # the thesis-faithful method, explicitly
