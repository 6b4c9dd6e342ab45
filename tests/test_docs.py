"""The documents' cross-references hold: every section that the code, the tests, the benchmarks and
docs/design.md cite by name (`README, "..."`, `docs/research-log.md, "..."`) is a heading of that
file, and every link from the README into the research log lands on a heading there."""

from __future__ import annotations

import functools
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = {"README": ROOT / "README.md", "docs/research-log.md": ROOT / "docs" / "research-log.md",
             "research-log.md": ROOT / "docs" / "research-log.md"}
CITING = sorted({*ROOT.glob("src/issrl/**/*.py"), *ROOT.glob("tests/**/*.py"), *ROOT.glob("benchmarks/*.py"),
                 ROOT / "docs" / "design.md"} - {Path(__file__).resolve()})
CITATION = re.compile(r"(?<![\w/])(README|docs/research-log\.md|research-log\.md)(?:, |,\s*#?\s*| | \()\"([^\"]{6,160})\"")


def _normal(text: str) -> str:
    """A name as cited or as headed: no backticks, comment marks or line breaks, lower case."""
    return re.sub(r"[\s#]+", " ", text.replace("`", "")).strip().lower()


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


def test_citation_pattern_reads_a_citation_across_a_line_break() -> None:
    text = '(README, "What the grid\n    # from the returns lacks") and docs/research-log.md, "Diagnosis"'
    assert [(d, _normal(n)) for d, n in CITATION.findall(text)] == [
        ("README", "what the grid from the returns lacks"), ("docs/research-log.md", "diagnosis")]


@pytest.mark.parametrize("path", CITING, ids=lambda p: str(p.relative_to(ROOT)))
def test_cited_sections_are_headings_of_the_cited_file(path: Path) -> None:
    missing = [f"{document}: {name!r}" for document, name in CITATION.findall(path.read_text())
               if not any(h.startswith(_normal(name)) for h in _cited_names(DOCUMENTS[document]))]
    assert not missing, f"{path.relative_to(ROOT)} cites sections that are not there: {missing}"


def test_readme_links_into_the_research_log_land_on_headings() -> None:
    anchors = {_anchor(h) for h in _headings(DOCUMENTS["docs/research-log.md"])}
    links = re.findall(r"\]\(docs/research-log\.md#([^)]+)\)", DOCUMENTS["README"].read_text())
    assert links, "the README links into the research log"
    assert not [a for a in links if a not in anchors]
