# Wind of eq. 4.4 blowing at theta = 45 deg about world z (0: +x along the wall; 90: +y into it).
description: "wind at 45 deg"
seed: 45
wind: {enabled: true, angle_deg: 45}
separation: {method: thesis}  # the thesis-faithful method, explicitly
