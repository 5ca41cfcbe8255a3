# Wind of eq. 4.4 blowing at theta = 60 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 60 deg"
seed: 60
wind: {enabled: true, angle_deg: 60}
separation: {method: thesis}  # the thesis-faithful method, explicitly
