"""The documents hold together and speak of the project: every section that the code, the tests,
the benchmarks, the research tools and the docs cite by name (`README, "..."`,
`docs/research-log.md, "..."`, `docs/environment.md, "..."`) or by finding (`docs/research-log.md,
F12`) is there; every link into the research log lands on a heading; no tracked file speaks of how
the work was organised (`WORK_UNIT`), only of the project; no docstring in src/ reports a measured
percentage (results live in the docs); and the README stays a manual of at most 250 lines."""

from __future__ import annotations

import ast
import functools
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
DOCUMENTS = {
    "README": ROOT / "README.md", "docs/research-log.md": DOCS / "research-log.md", "research-log.md": DOCS / "research-log.md",
    "docs/environment.md": DOCS / "environment.md", "environment.md": DOCS / "environment.md",
    "docs/learner.md": DOCS / "learner.md", "docs/experiments.md": DOCS / "experiments.md",
}
CITING = sorted({*ROOT.glob("src/issrl/**/*.py"), *ROOT.glob("src/issrl/**/*.toml"), *ROOT.glob("tests/**/*.py"),
                 *ROOT.glob("benchmarks/*.py"), *ROOT.glob("research/**/*.py"), *DOCS.glob("*.md"),
                 ROOT / "README.md", ROOT / "research" / "README.md"} - {Path(__file__).resolve()})
_NAMES = "|".join(re.escape(name) for name in sorted(DOCUMENTS, key=len, reverse=True))
CITATION = re.compile(rf"(?<![\w/])({_NAMES})(?:, |,\s*#?\s*| | \()\"([^\"]{{6,160}})\"")
FINDING = re.compile(r"research-log\.md, F(\d+)(?:-F(\d+))?")
LOG_LINK = re.compile(r"research-log\.md#([\w\-]+)")
FINDING_PREFIX = re.compile(r"^f\d+\. ")


def _normal(text: str) -> str:
    """A name as cited or as headed: no backticks, comment marks, line breaks or finding number, lower case."""
    return FINDING_PREFIX.sub("", re.sub(r"[\s#]+", " ", text.replace("`", "")).strip().lower())


@functools.cache
def _headings(path: Path) -> tuple[str, ...]:
    """The file's headings outside fenced code (read once per file for all the cases)."""
    found, fenced = [], False
    for line in path.read_text().splitlines():
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and (m := re.match(r"#+ (.*)", line)):
            found.append(m.group(1))
    return tuple(found)


@functools.cache
def _cited_names(path: Path) -> tuple[str, ...]:
    """The file's headings as a citation names them (`_normal`)."""
    return tuple(_normal(h) for h in _headings(path))


def _anchor(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower().replace("`", "")).replace(" ", "-")


def _findings() -> set[int]:
    return {int(m.group(1)) for h in _headings(DOCUMENTS["research-log.md"]) if (m := re.match(r"F(\d+)\. ", h))}


def test_citation_pattern_reads_a_citation_across_a_line_break() -> None:
    text = '(README, "What the grid\n    # from the returns lacks") and docs/research-log.md, "Diagnosis"'
    assert [(d, _normal(n)) for d, n in CITATION.findall(text)] == [
        ("README", "what the grid from the returns lacks"), ("docs/research-log.md", "diagnosis")]
    assert _normal("F12. Diagnosis: which part") == "diagnosis: which part"


@pytest.mark.parametrize("path", CITING, ids=lambda p: str(p.relative_to(ROOT)))
def test_cited_sections_and_findings_are_there(path: Path) -> None:
    text = path.read_text()
    missing = [f"{document}: {name!r}" for document, name in CITATION.findall(text)
               if not any(h.startswith(_normal(name)) for h in _cited_names(DOCUMENTS[document]))]
    numbers = _findings()
    missing += [f"F{n}" for first, last in FINDING.findall(text)
                for n in range(int(first), int(last or first) + 1) if n not in numbers]
    anchors = {_anchor(h) for h in _headings(DOCUMENTS["research-log.md"])}
    missing += [f"#{a}" for a in LOG_LINK.findall(text) if a not in anchors]
    assert not missing, f"{path.relative_to(ROOT)} cites what is not there: {missing}"


def test_the_research_log_is_dated_numbered_findings() -> None:
    headings = [h for h in _headings(DOCUMENTS["research-log.md"]) if re.match(r"F\d+\. ", h)]
    assert [int(h.split(".")[0][1:]) for h in headings] == list(range(1, len(headings) + 1))
    text = DOCUMENTS["research-log.md"].read_text()
    for number in range(1, len(headings) + 1):
        body = text.split(f"\n## F{number}. ", 1)[1].split("\n", 3)
        assert re.match(r"\*2026-\d\d-\d\d, commit [0-9a-f]{7}\.\*", body[2]), (number, body[2])


def _tracked() -> list[Path]:
    listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / name for name in listed if (ROOT / name).suffix in {".py", ".md", ".toml", ".txt", ".cfg", ""}
            and (ROOT / name).is_file()]


WORK_UNIT = re.compile(r"\b" + "sess" + r"ions?\b", re.IGNORECASE)
"""The word for a stretch of the team's work, spelled apart so that this file does not hold it."""


def test_no_tracked_file_speaks_of_how_the_work_was_organised() -> None:
    found = [f"{path.relative_to(ROOT)}:{n}" for path in _tracked()
             for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1) if WORK_UNIT.search(line)]
    assert not found, found


SPECIFIED = {"10", "50", "80", "95"}
"""Percentages a docstring may state because they specify, not report: section 6's share of random
actions, the success levels the tables count trials to, the bootstrap intervals' level."""


@pytest.mark.parametrize("path", sorted(ROOT.glob("src/issrl/**/*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_docstring_in_src_reports_a_percentage(path: Path) -> None:
    reported = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str):
            reported += [m for m in re.findall(r"(\d+(?:\.\d+)?) ?%", node.value.value) if m not in SPECIFIED]
    assert not reported, f"{path.relative_to(ROOT)}: {reported} % in a docstring; results belong in docs/"


def test_the_readme_is_a_manual_of_at_most_250_lines() -> None:
    lines = DOCUMENTS["README"].read_text().splitlines()
    assert len(lines) <= 250, len(lines)
    assert lines[2:6] == ["```bash", "pip install -e . && issrl shoot", 'pip install -e ".[test]" && python -m pytest', "```"]


@pytest.mark.slow
def test_the_readme_tour_runs_as_written(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The tour's Python blocks, one after another as a reader would paste them, in an empty folder."""
    blocks = re.findall(r"```python\n(.*?)```", DOCUMENTS["README"].read_text(), re.S)
    assert len(blocks) >= 2
    monkeypatch.chdir(tmp_path)
    namespace: dict[str, object] = {}
    exec(compile("\n".join(blocks), "README.md", "exec"), namespace)
    assert (tmp_path / "runs" / "my-model" / "agent.json").exists()
    assert len(namespace["log"]) == 300  # type: ignore[arg-type]
