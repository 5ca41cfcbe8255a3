"""Recheck the constants chosen on benchmark runs (the wind banks' WIND_LEVELS and WIND_STAY,
IDENT_MOTION_GATE, NOISE_FORGETTING, EASI_STEP) on held-out runs: each method replayed on each
run's log with the constant varied, the scenario's believed model (the default mismatch) unless
said exact.

    HEXSEP_SCENARIOS=scenarios_heldout hexsep simulate --scenario gust_30_cop --out R/gust_30_cop
    HEXSEP_SCENARIOS=scenarios_heldout hexsep simulate --scenario shift_60_gust --out R/shift_60_gust
    HEXSEP_SCENARIOS=scenarios_heldout python scripts/heldout_constants.py R/gust_30_cop R/shift_60_gust

Prints one Markdown table: separation error (F_inte_hat vs F_inte_filt, state-3) [N].
"""

from __future__ import annotations

import sys
from pathlib import Path

import hexsep.separation.aero_model as aero_model
import hexsep.separation.online_ica as online_ica
from hexsep.results import read_series
from hexsep.scenario import LoadScenario, believed_model
from hexsep.separation.phases import phase_config
from hexsep.separation.replay import method_errors, replay

LEVELS = [(0.003, 0.02, 0.05), (0.003, 0.02, 0.1), (0.003, 0.02, 0.2), (0.01, 0.05, 0.2)]
"""Model sets tried for both wind banks (the contact's and the identification's)."""

CASES = [
    ("hover_baseline", None, None, None, False),
    ("lever_arm", None, None, None, False),
    *[("aero_model (exact)", aero_model, "WIND_LEVELS", v, True) for v in LEVELS],
    *[("aero_ident", aero_model, "WIND_LEVELS", v, False) for v in LEVELS],
    *[("aero_ident", aero_model, "WIND_STAY", v, False) for v in (0.9, 0.95, 0.98)],
    *[("aero_ident", aero_model, "IDENT_MOTION_GATE", v, False) for v in (0.1, 0.15, 0.3)],
    *[("aero_ident", aero_model, "NOISE_FORGETTING", v, False) for v in (1 / 50, 1 / 200, 1 / 800)],
    *[("online_ica", online_ica, "EASI_STEP", v, False) for v in (1e-4, 5e-4, 2e-3)],
]


def main(runs: list[str]) -> None:
    data = []
    for run in runs:
        name = Path(run).name
        data.append((name, LoadScenario(name), read_series(Path(run) / "timeseries.csv")))
    print("| method | constant | " + " | ".join(n for n, _, _ in data) + " |")
    print("|---|---|" + "---|" * len(data))
    for label, module, constant, value, exact in CASES:
        method = label.split(" ")[0]
        saved = getattr(module, constant) if module else None
        defaults = online_ica.OnlineICAEstimator.__init__.__kwdefaults__
        if module:
            setattr(module, constant, value)
            if constant == "WIND_LEVELS":  # the identification's bank has the same rates
                module.IDENT_WIND_LEVELS = value
            if constant == "EASI_STEP":  # bound as the constructor's default
                defaults["step"] = value
        try:
            cells = []
            for _, scenario, series in data:
                r = replay(series, method, seed=scenario.seed, config=phase_config(scenario),
                           model=believed_model(scenario, exact=exact))
                cells.append(f"{method_errors(series, r.F_inte_hat)['separation']['total']:.3f}")
        finally:
            if module:
                setattr(module, constant, saved)
                if constant == "WIND_LEVELS":
                    module.IDENT_WIND_LEVELS = saved
                defaults["step"] = online_ica.EASI_STEP
        what = ""
        if module:
            shown = value if isinstance(value, tuple) else f"{value:g}"
            what = f"{constant} = {shown}" + (" (chosen)" if value == saved else "")
        print(f"| {label} | {what} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
