"""Every relative link in the README, models/README.md and docs/ leads somewhere.

The history of the recipe study lives in docs/rounds/ and its data in docs/study/; pages link
each other, the configs and the figures by relative path. A page that moves, or a heading that
is renamed, breaks links silently on GitHub; this test names each broken one.
"""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
FENCE = re.compile(r"```.*?```", re.S)


def _pages() -> list[Path]:
    return [ROOT / "README.md", ROOT / "models" / "README.md",
            *sorted((ROOT / "docs").rglob("*.md"))]


def _anchors(page: Path) -> set[str]:
    """GitHub's heading anchors of a page: lower case, punctuation out, spaces to hyphens;
    a repeated heading gets -1, -2, ..."""
    found: set[str] = set()
    count: dict[str, int] = {}
    for line in FENCE.sub("", page.read_text()).splitlines():
        if not re.match(r"#{1,6} ", line):
            continue
        slug = re.sub(r"[^\w\- ]", "", line.lstrip("#").strip().lower()).replace(" ", "-")
        n = count.get(slug, 0)
        count[slug] = n + 1
        found.add(slug if n == 0 else f"{slug}-{n}")
    return found


def test_every_relative_link_resolves():
    broken = []
    checked = 0
    for page in _pages():
        for target in LINK.findall(FENCE.sub("", page.read_text())):
            if re.match(r"[a-z]+:", target):  # http:, https:, mailto:
                continue
            checked += 1
            path, _, anchor = target.partition("#")
            dest = (page.parent / path).resolve() if path else page
            where = f"{page.relative_to(ROOT)}: {target}"
            if not dest.exists():
                broken.append(f"{where} (no such file)")
            elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
                broken.append(f"{where} (no such heading)")
    assert checked > 100  # the pages do link each other: a parser that finds none is wrong
    assert not broken, "\n".join(broken)


def test_the_training_page_is_short_and_the_rounds_have_an_index():
    assert len((ROOT / "docs" / "training.md").read_text().splitlines()) <= 220
    index = (ROOT / "docs" / "rounds" / "README.md").read_text()
    for n in range(1, 27):
        assert (ROOT / "docs" / "rounds" / f"round{n}.md").is_file()
        assert f"round{n}.md" in index
