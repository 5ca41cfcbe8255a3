"""What a log's methods believe about its vehicle, from ``--set`` / ``--scenario-file``.

The methods believe the estimator section of a scenario, never its plant, in the loop and
on a log alike (docs/methods.md, "What the methods believe"): the physics methods'
tool tip is ``estimator.p_BE`` (0.5 m along +y unless the section says otherwise). For a
log it comes from the same YAML the loop takes: a scenario file's ``estimator:`` section
(the file is checked whole, as the loop checks it; ``exact: true`` takes its plant's
values), then ``--set '{estimator: {p_BE: [0, 0.8, 0]}}'`` snippets (later ones win; a log's
``--set`` holds only the estimator section). None given keeps the stated default mismatch.
"""

from __future__ import annotations

from pathlib import Path

from hexsep.errors import ConfigError


def _document(text: str, what: str):
    import yaml

    from hexsep.validation import check_yaml_structure

    check_yaml_structure(text, what)
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ConfigError(f"{what}: not valid YAML ({' '.join(str(e).split())})") from None
    if data is None:
        raise ConfigError(f"{what}: empty; write a mapping like '{{estimator: {{p_BE: "
                          "[0, 0.8, 0]}}'")
    if not isinstance(data, dict):
        raise ConfigError(f"{what}: the document must be a mapping, got {data!r}")
    return data


def log_believed_model(overrides=(), scenario_file: str | Path | None = None):
    """The :class:`~hexsep.separation.model.EstimatorParams` a log's methods believe (the
    scenario file's estimator section, then the overrides), None if neither is given.

    A ``--set`` for a log may only hold ``estimator``; a scenario file may hold anything (it
    is validated as a scenario; the methods get its estimator section only).
    """
    overrides = list(overrides)
    if scenario_file is None and not overrides:
        return None
    for text in overrides:
        what = f"override {text!r}"
        extra = [k for k in _document(text, what) if k != "estimator"]
        if extra:
            hint = (" (the plant's rod: the methods believe estimator.p_BE, e.g. "
                    "'{estimator: {p_BE: [0, 0.8, 0]}}')" if extra[0] == "hexarotor" else "")
            raise ConfigError(f"{what}: {extra[0]} does not apply to a log{hint}; allowed: "
                              "estimator")
    from hexsep.scenario import LoadBelievedModel

    if scenario_file is not None:
        try:
            Path(scenario_file).read_text()
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError(f"--scenario-file {scenario_file}: cannot be read: {e}") from None
    return LoadBelievedModel(scenario_file, overrides=overrides)
