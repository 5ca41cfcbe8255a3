"""The figures the README and docs quote agree with the committed result files they name."""

import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("doc_figures", ROOT / "scripts/doc_figures.py")
doc_figures = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(doc_figures)

# The README's sections whose every decimal figure must come from a result file.
RESULT_SECTIONS = ("## Results of the default run", "## What the studies found")


def test_every_figure_of_the_docs_agrees_with_its_result_file():
    problems = [p for path in doc_figures.documents() for p in doc_figures.differences(path)]
    assert not problems, "\n".join(problems) + "\n(rerun: python scripts/doc_figures.py)"


def test_the_readme_quotes_no_result_figure_by_hand():
    """Outside a marker, the README's result sections hold no decimal figure (a figure
    typed by hand goes stale when the study is rerun)."""
    text = (ROOT / "README.md").read_text()
    for heading in RESULT_SECTIONS:
        start = text.index(heading)
        end = text.find("\n## ", start + len(heading))
        section = text[start:end if end > 0 else None]
        bare = doc_figures.TABLE.sub("", doc_figures.FIGURE.sub("", section))
        bare = re.sub(r"`[^`]*`", "", bare)  # commands and names, not figures
        # The thesis's numbered parts (Table 4.1, Figure 5.6, §6.4, eq. 2.5) are not figures.
        bare = re.sub(r"(Table|Figure|Fig\.|eq\.|§)\s?\d+\.\d+", "", bare)
        assert not re.findall(r"\d+\.\d+", bare), (heading, re.findall(r".{0,30}\d+\.\d+.{0,10}",
                                                                         bare))


def _doc(tmp_path, figure_text, data):
    (tmp_path / "r.json").write_text(json.dumps(data))
    doc = tmp_path / "README.md"
    doc.write_text("x <!--fig r.json: [a/[m=b]/v] / [c] | .2f-->" + figure_text
                   + "<!--/fig--> N\n")
    return doc


def test_a_figure_that_differs_from_its_file_is_found_and_rewritten(tmp_path):
    data = {"a": [{"m": "z", "v": 1.0}, {"m": "b", "v": 3.0}], "c": 2.0}
    doc = _doc(tmp_path, "1.40", data)
    problems = doc_figures.differences(doc, tmp_path)
    assert len(problems) == 1 and "'1.40' should be '1.50'" in problems[0], problems
    rendered, errors = doc_figures.render(doc.read_text(), tmp_path)
    assert not errors and ">1.50<" in rendered
    assert not doc_figures.differences(_doc(tmp_path, "1.50", data), tmp_path)


@pytest.mark.parametrize("spec, message", [
    ("r.json: [a/[m=q]/v] | .2f", "matches 0 elements"),
    ("r.json: [nope] | .2f", "no key 'nope'"),
    ("missing.json: [c] | .2f", "cannot be read"),
    ("r.json [c] .2f", "is 'FILE: EXPR | FMT'"),
])
def test_a_marker_that_names_nothing_is_an_error(tmp_path, spec, message):
    (tmp_path / "r.json").write_text(json.dumps({"a": [{"m": "b", "v": 1}], "c": 2.0}))
    with pytest.raises(doc_figures.FigureError, match=re.escape(message)):
        doc_figures.evaluate(spec, tmp_path)


def test_a_table_is_rendered_from_its_file(tmp_path):
    data = {"ranking": [{"method": "a", "mean_total": 0.5, "worse_than_baseline": [],
                         "same_as": None, "same_as_runs": 3, "rank": 1},
                        {"method": "b", "mean_total": 0.75, "worse_than_baseline": ["s"],
                         "same_as": "a", "same_as_runs": 0, "rank": 2}]}
    (tmp_path / "r.json").write_text(json.dumps(data))
    rendered, errors = doc_figures.render("<!--table ranking r.json-->\nold\n<!--/table-->",
                                          tmp_path)
    assert not errors
    assert "| 1 | `a` | 0.500 | yes | in 3 runs |" in rendered
    assert "| 2 | `b` | 0.750 | no (worse in 1 scenario) | `a` |" in rendered
