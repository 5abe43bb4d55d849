"""The README and docs/ name files and options that exist: every repository path written in
backticks or linked, with ``{a,b}`` alternatives and ``*`` patterns expanded, matches at least
one file, and every ``--option`` written after a ``scripts/NAME.py`` command (there and in the
committed reproduction scripts under docs/results/) is one that script defines."""

import re
from pathlib import Path

import pytest

import icub_collab_env

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
#: Where repository paths start; ``results/`` is the scripts' git-ignored output folder and
#: ``../shared`` lies outside the repository.
PREFIXES = ("docs/", "scripts/", "tests/", "assets/", "predictor/", "icub_collab_env/", ".ci/")
ENV_IDS = {env_id for env_id, _, _ in icub_collab_env.ALL_ENV_IDS}


def expand(path: str) -> list[str]:
    """``a/{b,c}.json`` -> ``a/b.json``, ``a/c.json`` (nested braces too)."""
    m = re.search(r"\{([^{}]*)\}", path)
    if m is None:
        return [path]
    return [
        p
        for alt in m.group(1).split(",")
        for p in expand(path[: m.start()] + alt + path[m.end() :])
    ]


def referenced_paths(page: Path) -> list[tuple[int, str]]:
    """(line number, path) of every repository path a page names."""
    out = []
    for i, line in enumerate(page.read_text().splitlines(), start=1):
        names = re.findall(r"`([^`\s]+)`", line) + re.findall(r"\]\(([^)#\s]+)\)", line)
        for name in names:
            name = name.rstrip(".,:;)").split("::")[0]  # pytest node ids name their file
            if name.startswith("../") and not name.startswith("../shared"):
                name = str((page.parent / name).resolve().relative_to(ROOT))
            if not name.startswith(PREFIXES) or name in ENV_IDS or "<" in name:
                continue  # not a path, an env id, or a placeholder such as seed<S>
            out.extend((i, p) for p in expand(name))
    return out


def exists(path: str, page: Path) -> bool:
    return any(any(base.glob(path)) or (base / path).exists() for base in (ROOT, page.parent))


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_path_a_page_names_exists(page):
    missing = [f"{page.name}:{i}: {p}" for i, p in referenced_paths(page) if not exists(p, page)]
    assert not missing, "\n".join(missing)


def test_the_check_sees_the_paths_and_catches_a_missing_one(tmp_path):
    """Negative control: the pages do name many paths, and a made-up one is reported."""
    assert sum(len(referenced_paths(p)) for p in PAGES) > 100
    page = tmp_path / "page.md"
    page.write_text("See `docs/results/predictor/{bench_quiet_2026-12-13,no_such_run}.json`.\n")
    found = referenced_paths(page)
    assert [p for _, p in found] == [
        "docs/results/predictor/bench_quiet_2026-12-13.json",
        "docs/results/predictor/no_such_run.json",
    ]
    assert [exists(p, page) for _, p in found] == [True, False]


#: The committed shell scripts that regenerate results call the scripts too.
COMMAND_PAGES = [*PAGES, *sorted((ROOT / "docs" / "results").rglob("*.sh"))]


def script_options(page: Path) -> list[tuple[int, str, str]]:
    """(line, script name, option) of every option a page passes to ``scripts/*.py``; lines are
    counted once shell continuation lines are joined."""
    text = re.sub(r"\\\n\s*", " ", page.read_text())  # join shell continuation lines
    out = []
    for i, line in enumerate(text.splitlines(), start=1):
        for m in re.finditer(r"scripts/(\w+)\.py([^`|\n;&]*)", line):
            for option in re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", m.group(2)):
                out.append((i, m.group(1), option))
    return out


def defines(script: str, option: str) -> bool:
    path = ROOT / "scripts" / f"{script}.py"
    src = path.read_text() if path.exists() else ""
    return f'"{option}"' in src or f"'{option}'" in src


@pytest.mark.parametrize("page", COMMAND_PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_option_a_page_passes_to_a_script_exists(page):
    unknown = [
        f"{page.name}:{i}: scripts/{s}.py {o}"
        for i, s, o in script_options(page)
        if not defines(s, o)
    ]
    assert not unknown, "\n".join(unknown)


def test_the_option_check_sees_the_commands_and_catches_a_made_up_option(tmp_path):
    """Negative control: hundreds of options are checked, and an unknown one is reported."""
    assert sum(len(script_options(p)) for p in COMMAND_PAGES) > 300
    page = tmp_path / "run.sh"
    page.write_text("python scripts/evaluate.py --env heights \\\n    --no-such-option 3\n")
    found = script_options(page)
    assert found == [(1, "evaluate", "--env"), (1, "evaluate", "--no-such-option")]
    assert [defines(s, o) for _, s, o in found] == [True, False]


def slug(heading: str, seen: dict[str, int]) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens, ``-1``,
    ``-2``, ... for repeats."""
    s = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
    k = seen.get(s, 0)
    seen[s] = k + 1
    return f"{s}-{k}" if k else s


def headings(text: str) -> list[tuple[int, str]]:
    """(level, text) of the page's headings outside code blocks."""
    out, fence = [], False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        elif not fence and (m := re.match(r"^(#{1,6}) (.+)$", line)):
            out.append((len(m.group(1)), m.group(2)))
    return out


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_in_page_links_reach_a_heading_and_the_contents_list_every_section(page):
    """Every ``(#anchor)`` link names a heading of its page; a page's "Contents" list names
    each of its level-2 and level-3 sections, in order."""
    text = page.read_text()
    seen: dict[str, int] = {}
    anchored = [(level, slug(h, seen)) for level, h in headings(text)]
    anchors = {a for _, a in anchored}
    broken = [a for a in re.findall(r"\]\(#([^)\s]+)\)", text) if a not in anchors]
    assert not broken, f"{page.name}: links to no heading: {broken}"
    if "\n## Contents\n" in text:
        block = text.split("\n## Contents\n", 1)[1].split("\n## ", 1)[0]
        listed = re.findall(r"\]\(#([^)\s]+)\)", block)
        sections = [a for level, a in anchored if level in (2, 3) and a != "contents"]
        assert listed == sections, f"{page.name}: the Contents list is not the page's sections"
