# Held-out (issue 11): thesis wind of eq. 4.4 at 20 deg, an angle and a seed not in scenarios/.
description: "held-out: thesis wind at 20 deg"
seed: 2020
wind: {enabled: true, angle_deg: 20}
separation: {method: hover_baseline}
