"""What users read carries no internal-process words: no "seed 001", no issue numbers, no
"recollection", no link to a DESIGN.md outside the project, no path into the project's
working notes and data (``shared/...``); papers are cited by authors and title.

Scanned: every .md under docs/ (the generated docs/formats/ pages too), README.md, the
packaged catalogue data, the browser pages (templates and script), the registry's reference
strings, and the ``--help`` text of every CLI command. Every registered model has a docs page.
"""

from __future__ import annotations

import re
from pathlib import Path

import click
import pytest
import typer.main
from typer.testing import CliRunner

import terramech as tm
from terramech.cli._app import app

ROOT = Path(__file__).resolve().parents[1]
CATALOGUE = ROOT / "src" / "terramech" / "catalogue" / "data"

#: Words that belong to how the project was built, not to what a user reads.
FORBIDDEN = re.compile(
    r"seed \d|seeds/|\bseed's\b|\bthe seed\b(?!ed)|\bseed paper|\bissue \d|recollection"
    r"|(?-i:DESIGN\.md)|\bsession\b(?! storage)|\bshared/",
    re.IGNORECASE,
)


def _hits(text: str) -> list[str]:
    out = []
    for i, line in enumerate(text.splitlines(), 1):
        for m in FORBIDDEN.finditer(line):
            out.append(f"line {i}: ...{line[max(0, m.start() - 40) : m.end() + 40]}...")
    return out


def test_the_pattern_catches_the_words_and_spares_the_legitimate_ones():
    for bad in ["(seed 002)", "shared/seeds/004", "the seed's Table 2", "Issue 7 sets",
                "an earlier recollection", "see DESIGN.md", "in this session",
                "(shared/data/soils_wong_bekker.csv)", "shared/notes/x.md"]:  # fmt: skip
        assert _hits(bad), bad
    for fine in ["seeded hypothesis examples", "np.random.default_rng(seed)", "test_seed_case.py",
                 "tissue 7", "Varghese et al. (the CEL paper)", "a shared cache",
                 "unshared/x", "kept in its session storage"]:  # fmt: skip
        assert not _hits(fine), fine


WEB_UI = ROOT / "src" / "terramech" / "web" / "ui"
USER_FILES = sorted(
    [
        *(ROOT / "docs").rglob("*.md"),
        ROOT / "README.md",
        *CATALOGUE.glob("*"),
        # the browser pages' words: templates and the script's messages
        *(WEB_UI / "templates").glob("*.html"),
        *(WEB_UI / "static").glob("*.js"),
    ]
)


@pytest.mark.parametrize("path", USER_FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_docs_readme_and_catalogue_use_no_internal_words(path):
    assert _hits(path.read_text()) == []


@pytest.mark.parametrize("model", [m.name for m in tm.models()])
def test_registry_references_cite_papers_not_internal_names(model):
    info = tm.get_model(model)
    assert _hits(info.reference) == []
    assert _hits(info.summary) == []


def _commands(group: click.Group, prefix: tuple[str, ...] = ()):
    for name, cmd in group.commands.items():
        yield (*prefix, name)
        if isinstance(cmd, click.Group):
            yield from _commands(cmd, (*prefix, name))


COMMANDS = [(), *_commands(typer.main.get_command(app))]


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c) or "terramech")
def test_cli_help_uses_no_internal_words(command):
    result = CliRunner().invoke(app, [*command, "--help"])
    assert result.exit_code == 0, result.output
    assert _hits(result.output) == []


def test_every_model_has_a_docs_page_and_models_md_links_it():
    models_md = (ROOT / "docs" / "models.md").read_text()
    for m in tm.models():
        link = re.search(rf"- `{m.name}`: \[([^\]]+)\]", models_md)
        assert link, f"docs/models.md links no page for {m.name}"
        assert (ROOT / "docs" / link.group(1)).is_file(), link.group(1)


def test_readme_links_resolve():
    text = (ROOT / "README.md").read_text()
    for target in re.findall(r"\]\(((?:docs|benchmarks)/[^)#]+)", text):
        assert (ROOT / target).exists(), target
