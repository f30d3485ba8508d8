"""The README and docs/ as a newcomer meets them: short, self-contained, nothing dangling.

Checks every relative link and every repository path the README names, that each picture
says which command makes it (and that ``docs/make_images.sh`` makes it), the quick-start
test command CI runs, and words that only make sense inside the project's own process.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
PAGES = [README, *DOCS, ROOT / "bench" / "README.md", ROOT / "models" / "README.md"]
PYTEST = ".venv/bin/python -m pytest -q -n auto --dist worksteal"
"""The suite on every core (pytest-xdist; docs/development.md)."""
TEST_COMMAND = f"python3 -m venv .venv && .venv/bin/pip install -e '.[test]' && {PYTEST}"
REPO_DIRS = ("docs/", "models/", "scenarios/", "examples/", "controllers/", "quadsim/", "bench/")
_SOURCES = (".py", ".yaml", ".xml", ".md", ".sh", "/")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")
CODE = re.compile(r"`([^`\n]+)`")
INTERNAL = re.compile(
    r"\bthis session\b|\bsessions?\b|\bissues? ?#?\d|\bissue's\b|READING\.md|DESIGN\.md|"
    r"\.\./shared|/work/|lead-owned",
    re.IGNORECASE,
)


def _links(page: Path) -> list[Path]:
    out = []
    for target in LINK.findall(page.read_text(encoding="utf-8")):
        if re.match(r"[a-z]+://|mailto:|#", target):
            continue
        out.append((page.parent / target.split("#")[0]).resolve())
    return out


def test_readme_is_short() -> None:
    assert len(README.read_text(encoding="utf-8").splitlines()) <= 250


def test_quick_start_keeps_the_ci_test_command() -> None:
    assert TEST_COMMAND in README.read_text(encoding="utf-8").splitlines()
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert ci[-1].endswith(f"&& {PYTEST}")  # CI runs the suite exactly as the README says


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_exists(page: Path) -> None:
    missing = [p for p in _links(page) if not p.exists()]
    assert not missing, f"{page.name} links to missing {missing}"


def test_every_repository_path_the_readme_names_exists() -> None:
    names = [
        c.split()[0].rstrip(".,;:)")
        for c in CODE.findall(README.read_text(encoding="utf-8"))
        if c.startswith(REPO_DIRS)
    ]
    assert "docs/make_images.sh" in names and "models/" in names  # premise: paths are found
    missing = [n for n in names if not any(ch in n for ch in "<*") and not (ROOT / n).exists()]
    assert not missing


@pytest.mark.parametrize("page", [README, *DOCS], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_picture_names_the_command_that_makes_it(page: Path) -> None:
    lines = page.read_text(encoding="utf-8").splitlines()
    script = (ROOT / "docs" / "make_images.sh").read_text(encoding="utf-8")
    for i, line in enumerate(lines):
        for target in IMAGE.findall(line):
            caption = " ".join(lines[i + 1 : i + 5])
            assert re.search(r"`(quadsim |docs/make_images\.sh)", caption), (page.name, target)
            assert (page.parent / target).is_file(), target
            assert Path(target).name in script, f"docs/make_images.sh does not make {target}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_words_from_the_project_process(page: Path) -> None:
    hits = [
        f"{n}: {line.strip()}"
        for n, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1)
        if INTERNAL.search(line)
    ]
    assert not hits


def test_readme_shows_the_main_job_output_and_picture_first() -> None:
    text = README.read_text(encoding="utf-8")
    first_image = IMAGE.search(text)
    assert first_image and first_image.group(1) == "docs/images/takeoff.png"
    for line in ("scenario   tilted_deck", "take-off   clean", "outputs    runs/tilted_deck/"):
        assert line in text


@pytest.mark.parametrize("page", [README, *DOCS], ids=lambda p: str(p.relative_to(ROOT)))
def test_repository_paths_in_docs_exist(page: Path) -> None:
    """Backticked source files and folders (``quadsim/...py``, ``tests/.../``) named in the
    docs exist (outputs such as ``bench/results.json`` are not sources)."""
    text = " ".join(page.read_text(encoding="utf-8").split())
    names = re.findall(
        r"`((?:quadsim|controllers|tests|examples|scenarios|models|bench)/[^`\s]+)`", text
    )
    sources = [
        n.rstrip(".,;:)")
        for n in names
        if not any(c in n for c in "<*{") and n.rstrip(".,;:)").endswith(_SOURCES)
    ]
    missing = [n for n in sources if not (ROOT / n).exists()]
    assert not missing, missing


def test_the_python_example_runs_and_its_take_off_is_clean() -> None:
    """The README's Python block, run as written: the take-off it shows is a clean one."""
    block = re.search(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)
    assert block is not None
    names: dict = {}
    exec(compile(block.group(1), "README.md", "exec"), names)
    assert names["scores"]["takeoff"]["clean"] is True
    assert names["tel"]["time"][-1] > 11.9  # the whole 12 s run
    assert set(names["runs"]) == {"ladrc", "pid"}
