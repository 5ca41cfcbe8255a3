"""REPORT.md of ``hexsep compare``: the tables and the targets, from compare.json.

``render(result)`` makes the Markdown text of the dict that
:func:`hexsep.studies.compare.run.collect` returns and ``run_compare`` writes as compare.json,
so the report can be rebuilt from that file alone.
"""

from __future__ import annotations

from pathlib import Path

from hexsep.studies.compare.definitions import (
    CLAIRVOYANT,
    EQUAL_TOLERANCE,
    FOLDED,
    IDENTIFIED,
    NORMAL_SCENARIOS,
    REFERENCE,
    TARGET_SCENARIOS,
    THESIS,
)
from hexsep.studies.stats import mean_interval

TIME_TARGET = 15 * 60.0  # [s] 5 seeds over the default set on 2 cores


def _ci(entry: dict | None, scale: float = 1.0, digits: int = 3) -> str:
    if not entry or entry.get("mean") is None:
        return "n/a"
    m, lo, hi = (entry[k] * scale for k in ("mean", "low", "high"))
    if entry.get("n", 0) <= 1 or hi - lo == 0:
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _targets(result: dict) -> list[str]:
    methods = result["methods"]
    out = ["## Targets", ""]
    fam = result["families"].get("thesis_wind")
    ref = REFERENCE
    new = [m for m in methods if m not in (THESIS, ref)]  # the methods beyond the thesis's
    if fam and ref in methods and new:
        base = fam["methods"][ref]["separation"]["mean"]
        lower = [m for m in new if fam["methods"][m]["separation"]["mean"] is not None
                 and fam["methods"][m]["separation"]["mean"] < base]
        names = [n for n, e in result["scenarios"].items() if e["family"] == "thesis_wind"]
        per_angle = {}
        for m in new:
            diffs = [result["scenarios"][n]["methods"][m]["separation"]["mean"]
                     - result["scenarios"][n]["methods"][ref]["separation"]["mean"]
                     for n in names
                     if result["scenarios"][n]["methods"][m]["separation"]["mean"] is not None]
            per_angle[m] = (sum(d < -EQUAL_TOLERANCE for d in diffs),
                            sum(abs(d) <= EQUAL_TOLERANCE for d in diffs),
                            sum(d > EQUAL_TOLERANCE for d in diffs))
        verdict = "**met**" if lower else "**not met**"
        detail = "; ".join(
            f"{m} {fam['methods'][m]['separation']['mean']:.3f} N (lower / equal within "
            f"{EQUAL_TOLERANCE:g} N / higher at {'/'.join(map(str, per_angle[m]))} of "
            f"{len(names)} angles)"
            for m in new if fam["methods"][m]["separation"]["mean"] is not None)
        totals = "; ".join(f"{m} {fam['methods'][m]['total']['mean']:.3f} N" for m in new
                           if fam["methods"][m]["total"]["mean"] is not None)
        out.append(f"- A method beyond the thesis's with a lower separation error than "
                   f"hover_baseline on the thesis-wind scenarios (family mean over seeds): "
                   f"{verdict}. hover_baseline {base:.3f} N; {detail}. Total errors on the "
                   f"family: hover_baseline {fam['methods'][ref]['total']['mean']:.3f} N; "
                   f"{totals}.")
    else:
        out.append("- Thesis-wind target: not evaluated (no thesis-wind scenario, no "
                   "hover_baseline or no method beyond the thesis's in the run).")
    eligible = [r["method"] for r in result["ranking"] if r["default_eligible"]]
    ranked = [r for r in result["ranking"] if r["mean_total"] is not None]
    best = ranked[0]["method"] if ranked else None
    if best is None:
        out.append("- Default method: no method has results on every scenario; not evaluated.")
    else:
        if best in eligible:
            out.append(f"- Default method: the best-ranked method, `{best}`, has a total error "
                       "at most hover_baseline's in every scenario of the set: eligible.")
        else:
            worse = result["ranking"][0]["worse_than_baseline"]
            out.append(f"- Default method: the best-ranked method, `{best}`, is worse than "
                       f"hover_baseline in {', '.join(worse) or 'no scenario'}: not eligible. "
                       f"Eligible methods: {', '.join(eligible) or 'none'}.")
    airspeed = [n for n in ("wind_shift", "gust_45", "turbulence_moderate")
                if n in result["scenarios"]]
    if airspeed:
        for n in airspeed:
            e = result["scenarios"][n]["methods"]
            order = sorted((v["total"]["mean"], m) for m, v in e.items()
                           if v["total"]["mean"] is not None)
            out.append(f"- {n}: " + ", ".join(f"{m} {v:.3f} N" for v, m in order))
    wall = result["wall_time"]
    load = result.get("load_average")
    load_text = (f", load average at the end {load[0]:.1f} / {load[1]:.1f} / {load[2]:.1f} "
                 "(1/5/15 min)") if load else ""
    full = (result["seeds"] == 5 and not result.get("duration") and not result.get("overrides")
            and set(result["available"]) >= {"no_disturbance", "wind_45", "model_error"})
    runs = [r.get("wall_time", 0.0) for r in result["records"] if r.get("status") == "done"]
    if runs:
        replay = sum(r.get("replay_time", 0.0) for r in result["records"])
        exact = sum((r.get(CLAIRVOYANT) or {}).get("replay_time", 0.0)
                    for r in result["records"])
        load_text += (f"; the {len(runs)} runs took {min(runs):.0f} to {max(runs):.0f} s each "
                      f"(mean {sum(runs) / len(runs):.0f} s) in the workers, the replays of "
                      f"every method {replay:.0f} s in all"
                      + (f", of which {exact:.0f} s the exact-model replays of the clairvoyant"
                         if exact else ""))
    if full:
        verdict = "**met**" if wall < TIME_TARGET else f"**not met** by {wall - TIME_TARGET:.0f} s"
        out.append(f"- 5 seeds over the default set in under 15 min on 2 cores: {verdict} "
                   f"({wall:.0f} s with {result['jobs']} jobs, {result['cpu_count']} "
                   f"cores{load_text}).")
    else:
        out.append(f"- Wall time {wall:.0f} s with {result['jobs']} jobs{load_text} (not the "
                   "full 5-seed default set, so the 15-minute target is not evaluated).")
    return out


def _mean(entry) -> float | None:
    return None if not entry else entry.get("mean")


def _chosen(e: dict) -> str:
    """Which method the clairvoyant was in how many of a scenario's runs."""
    cl = e.get(CLAIRVOYANT, {})
    chosen = cl.get("chosen") or {}
    runs = sum(chosen.values())
    text = ", ".join(f"`{m}` in {k} of {runs}" for m, k in chosen.items()) or "none"
    if not cl.get("every_method", True):
        text += " (these records replayed only that method with the exact model)"
    return text


def _best(e: dict, key: str = "separation") -> tuple[str | None, float | None]:
    """The method with the lowest seed-mean ``key`` in a scenario entry (the clairvoyant,
    an exact-model reference, is not a method)."""
    rows = [(_mean(v.get(key)), m) for m, v in e["methods"].items()
            if _mean(v.get(key)) is not None]
    if not rows:
        return None, None
    value, m = min(rows)
    return m, value


def _holding_term(e: dict, m: str) -> str:
    """The separation error is F_inte_hat - F_inte_filt = the observer's own error + the
    budget's remainder (the lag is outside it): which of the two holds it."""
    b = e["methods"][m].get("budget") or {}
    terms = {k: _mean(b.get(k)) for k in ("observer", "remainder")}
    terms = {k: v for k, v in terms.items() if v is not None}
    if not terms:
        return "no budget"
    k = max(terms, key=terms.get)
    other = "remainder" if k == "observer" else "observer"
    name = {"observer": "the observer's own error", "remainder": "the budget's remainder"}
    return (f"held by {name[k]} ({terms[k]:.3f} N RMS; {name[other]} "
            f"{terms.get(other, float('nan')):.3f} N)")


def _model_targets(result: dict) -> list[str]:
    """The estimator-model targets (docs/methods.md), checked on the scenarios present."""
    sc = result["scenarios"]
    out = ["## Targets with the default mismatch (estimator model)", ""]
    names = [n for n in TARGET_SCENARIOS if n in sc and REFERENCE in sc[n]["methods"]]
    if not names:
        return [*out, "- Not evaluated: no target scenario in the run.", ""]
    for n in names:
        e = sc[n]
        m, value = _best(e)
        base = _mean(e["methods"][REFERENCE]["separation"])
        ratio = value / base if base else float("nan")
        verdict = "**met**" if ratio <= 0.25 else f"**missed** by {ratio - 0.25:.0%} of it"
        out.append(f"- {n}: best separation `{m}` {value:.3f} N = {ratio:.0%} of "
                   f"hover_baseline's {base:.3f} N (target <= 25 %): {verdict}; "
                   f"{_holding_term(e, m)}.")
        if n in NORMAL_SCENARIOS:
            my = _mean(e["methods"][m].get("separation_y"))
            by = _mean(e["methods"][REFERENCE].get("separation_y"))
            mb, vb = _best(e, "separation_y")
            if my is not None and by:
                r = vb / by
                v2 = "**met**" if r <= 0.35 else f"**missed** by {r - 0.35:.0%} of it"
                out.append(f"  - along the wall normal (body y): best `{mb}` {vb:.3f} N = "
                           f"{r:.0%} of hover_baseline's {by:.3f} N (target <= 35 %): {v2}.")
        ident = e["methods"].get(IDENTIFIED)
        cl = e.get(CLAIRVOYANT, {}).get("separation") or {}
        if ident and _mean(cl) and ident["separation"].get("n") == cl.get("n"):
            iv = _mean(ident["separation"])
            r = iv / _mean(cl)
            v3 = "**met**" if r <= 1.5 else f"**missed** by {r - 1.5:.2f}x"
            out.append(f"  - `{IDENTIFIED}` {iv:.3f} N against the clairvoyant {_mean(cl):.3f} N "
                       f"(per run the best method by total error with the plant's exact "
                       f"model: {_chosen(e)}): {r:.2f}x (target <= 1.5x): {v3}.")
        elif ident and _mean(cl):
            out.append(f"  - `{IDENTIFIED}` against the clairvoyant: not evaluated (results on "
                       f"{ident['separation'].get('n')} and {cl.get('n')} runs).")
    best_total = {}
    for n, e in sc.items():
        if REFERENCE not in e["methods"]:
            continue
        hb = _mean(e["methods"][REFERENCE]["total"])
        best_total[n] = hb
    for n in names:
        m, _ = _best(sc[n])
        worse = [k for k, hb in best_total.items()
                 if hb is not None and _mean(sc[k]["methods"][m]["total"]) is not None
                 and _mean(sc[k]["methods"][m]["total"]) > hb + EQUAL_TOLERANCE]
        verdict = "**met**" if not worse else "**missed** in " + ", ".join(worse)
        out.append(f"- `{m}` (best on {n}): total at most hover_baseline's in every scenario "
                   f"of the run: {verdict}.")
    out.append("")
    return out


def _budget_table(result: dict) -> list[str]:
    out = ["## Error budget", "",
           "Each method's state-3 error split three ways (`hexsep.metrics.error_budget`): "
           "*lag* F_inte_filt - F_inte (the observer's lag to the contact), *observer* F_obse - "
           "F_dist_filt (the observer's own error while the vehicle moves, against the true "
           "total disturbance through its own dynamics) and *remainder*, defined as what those "
           "two leave of the total, (F_dist_filt - F_inte_filt) - (F_obse - F_inte_hat): the "
           "air and tether forces through the observer's dynamics less what the method removes "
           "from F_obse. The three add up by construction. RMS totals [N], mean over seeds; "
           "the squares add up with the cross terms kept in compare.json (neither lag nor "
           "observer is a bound: a method can cancel part of the observer's error)."]
    out += ["", "| scenario | method | total | lag | observer | remainder |",
            "|---|---|---|---|---|---|"]
    for n, e in result["scenarios"].items():
        m, _ = _best(e)
        for method in dict.fromkeys([REFERENCE, m]):
            if method not in e["methods"]:
                continue
            v = e["methods"][method]
            b = v.get("budget") or {}
            out.append(f"| {n} | {method} | {_ci(v['total'])} | {_ci(b.get('lag'))} | "
                       f"{_ci(b.get('observer'))} | {_ci(b.get('remainder'))} |")
    return [*out, ""]


def _clairvoyant_table(result: dict) -> list[str]:
    """Every method's total error with the plant's exact model, the clairvoyant beside them
    (the lowest per run) and which method it was."""
    methods = result["methods"]
    out = ["## The clairvoyant: total error with the plant's exact model [N]", "",
           "Every method replayed again on each run with the plant's exact model and noise "
           "(`believed_model(scenario, exact=True)`); *clairvoyant* the mean over seeds of each "
           "run's lowest of them, *chosen* which method that was in how many runs. A method "
           "that reads no model gives here what it gives with the believed one.", "",
           "| scenario | clairvoyant | chosen | " + " | ".join(methods) + " |",
           "|---|---|---|" + "---|" * len(methods)]
    for name, e in result["scenarios"].items():
        cl = e.get(CLAIRVOYANT, {})
        exact = cl.get("methods") or {}
        out.append(f"| {name} | {_ci(cl.get('total'))} | {_chosen(e)} | " + " | ".join(
            _ci(exact.get(m, {}).get("total")) for m in methods) + " |")
    return [*out, ""]


def render(result: dict) -> str:
    """The report's Markdown text."""
    methods = result["methods"]
    lines = [
        "# Separation benchmark (`hexsep compare`)",
        "",
        f"{result['seeds']} seed(s) per scenario (the scenario's own seed + 0 ... "
        f"{result['seeds'] - 1}), every method replayed offline on each run's log "
        "(`hexsep.separation.replay.replay`, one sample record at a time as in the loop). "
        "Errors are "
        "state-3 RMSE totals [N] (sqrt of the summed per-axis MSE): *total* F_inte_hat vs "
        "F_inte; *observer* F_inte_filt vs F_inte (the observer's lag, the same for every "
        "method); *separation* F_inte_hat vs F_inte_filt. Cells: mean [95 % interval] over "
        "seeds (Student t; no interval where every seed gives the same number, e.g. without "
        "wind noise). A family's value at one seed is the mean over its scenarios.",
        "",
    ]
    lines += ["Every method believes the scenario's estimator section (by default a stated "
              "mismatch against the plant, docs/methods.md), never the plant's parameters. "
              "*clairvoyant*: per run, every method replayed again with the plant's exact "
              "model and noise, and the one with the lowest total error on that run (chosen "
              "with the truth, run by run: an oracle choice, so its mean is at or below every "
              "single exact-model method's); a reference beside the results, never ranked "
              "(each method's exact-model figures: the clairvoyant's table). Seed index 0 is "
              "each scenario as written; the others draw its uncertain parts "
              "(`hexsep.studies.uncertain`).", ""]
    folded = ", ".join(f"`{k}` (into `{v}`)" for k, v in FOLDED.items())
    lines += ["## Ranking", "",
              "Mean over the scenarios of each method's seed-mean total error; *default-"
              "eligible*: total error at most hover_baseline's in every scenario (equal within "
              f"{EQUAL_TOLERANCE:g} N counts as equal). *same as*: the runs (of all) in which "
              "the method's output equals an earlier method's within 1e-9 N on every sample; "
              "one equal in every run has no rank of its own. Folded: "
              f"{folded or 'none'}.", "",
              "| rank | method | mean total [N] | default-eligible "
              "| worse than hover_baseline in | same as (runs) |",
              "|---|---|---|---|---|---|"]
    n_runs = sum(1 for r in result["records"] if "methods" in r)
    for r in result["ranking"]:
        mean = "n/a" if r["mean_total"] is None else f"{r['mean_total']:.3f}"
        rank = r.get("rank")
        refs = sorted({v["same_as"]["same_as"] for rec in result["records"]
                       for m, v in rec.get("methods", {}).items()
                       if m == r["method"] and v.get("same_as")})
        same = (f"{', '.join(refs)} ({r.get('same_as_runs', 0)} of {n_runs})"
                if r.get("same_as_runs") else "")
        lines.append(f"| {rank if rank else '-'} | {r['method']} | {mean} | "
                     f"{'yes' if r['default_eligible'] else 'no'}"
                     f" | {', '.join(r['worse_than_baseline'])} | {same} |")
    lines += ["", "## By family", ""]
    for fam, entry in result["families"].items():
        lines += [f"### {fam} ({', '.join(entry['scenarios'])})", "",
                  f"Observer error (F_inte_filt vs F_inte): {_ci(entry['observer'])} N.", "",
                  "| method | total [N] | separation [N] |", "|---|---|---|"]
        for m in methods:
            e = entry["methods"][m]
            lines.append(f"| {m} | {_ci(e['total'])} | {_ci(e['separation'])} |")
        lines.append("")
    lines += ["## By scenario: total error [N]", "",
              "| scenario | raw | observer | " + " | ".join(methods) + " |",
              "|---|---|---|" + "---|" * len(methods)]
    for name, e in result["scenarios"].items():
        cells = [_ci(e["methods"][m]["total"]) for m in methods]
        lines.append(f"| {name} | {_ci(e['raw'])} | {_ci(e['observer'])} | "
                     + " | ".join(cells) + " |")
    for key, title in [("separation", "separation error"),
                       ("separation_y", "separation error along the wall normal (body y)")]:
        lines += ["", f"## By scenario: {title} [N]", "",
                  "| scenario | clairvoyant | " + " | ".join(methods) + " |",
                  "|---|---|" + "---|" * len(methods)]
        for name, e in result["scenarios"].items():
            cl = e.get(CLAIRVOYANT, {}).get(key)
            lines.append(f"| {name} | {_ci(cl)} | " + " | ".join(
                _ci(e["methods"][m].get(key)) for m in methods) + " |")
    lines += ["", *_clairvoyant_table(result)]
    lines += ["", *_budget_table(result)]
    lines += ["", "## Cost per sample", "",
              "Mean wall time of one `separator_step` (phase logic + the method's update, "
              "fits included) over each run's samples, then mean [95 % interval] over all "
              "runs; measured in the workers, so under the machine's load.", "",
              "| method | cost per sample [us] | max over scenarios [us] | runs with a failure |",
              "|---|---|---|---|"]
    for m in methods:
        costs = [e["methods"][m]["cost_per_sample"] for e in result["scenarios"].values()]
        means = [c["mean"] for c in costs if c["mean"] is not None]
        values = [r["methods"][m]["cost_per_sample"] for r in result["records"]
                  if r.get("methods", {}).get(m, {}).get("cost_per_sample") is not None]
        failures = sum(e["methods"][m]["failures"] for e in result["scenarios"].values())
        lines.append(f"| {m} | {_ci(mean_interval(values), 1e6, 1)} | "
                     f"{max(means) * 1e6 if means else float('nan'):.1f} | {failures} |")
    bad = [r for r in result["records"] if r.get("status") not in ("done", "skipped")]
    if bad:
        lines += ["", "## Runs that failed", ""]
        lines += [f"- {r['key']}: {r['status']}: {r.get('error', '')}" for r in bad]
    lines += ["", *_targets(result), "", *_model_targets(result)]
    if result.get("figures"):
        lines += ["## Figures", ""] + [f"![{Path(f).stem}]({f})" for f in result["figures"]]
        lines.append("")
    return "\n".join(lines)
