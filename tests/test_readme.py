"""The README stands alone (issue 21, item 8): no references outside the repository, every `run`
option documented, --no-record in the command table."""

from __future__ import annotations

import re
from pathlib import Path

from jsbsim_wake.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_the_readme_refers_to_nothing_outside_the_repository() -> None:
    links = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", README)
    relative = [t for t in links if not re.match(r"^[a-z]+://", t)]
    for target in relative:
        assert (ROOT / target).resolve().is_relative_to(ROOT), target
        assert (ROOT / target).exists(), target
    # paths in code spans that leave the repository (such as notes kept beside it)
    assert not re.findall(r"`\.\./[^`]*`", README)
    assert "NOTES.md" not in README
    # the conventions the code cites are in the README itself
    conventions = README.split("## Conventions", 1)[1].split("\n## ", 1)[0]
    for needle in ("counterclockwise", "p - p_eff", "tau <= 0", "Gamma = L / (rho V b')", "per degree",
                   "gust-{north,east,down}-fps", "geodetic"):
        assert needle in conventions, needle


def test_every_run_option_is_documented_and_the_table_lists_no_record() -> None:
    run = build_parser()._subparsers._group_actions[0].choices["run"]
    flags = {o for a in run._actions for o in a.option_strings if o.startswith("--") and o != "--help"}
    assert {"--no-record", "--record-rate", "--visual-rate", "--verbose"} <= flags
    assert [f for f in sorted(flags) if f not in README] == []
    table = README.split("## Command line", 1)[1].split("\n## ", 1)[0]
    row = next(line for line in table.splitlines() if line.startswith("| `jsbsim-wake run SCENARIO ["))
    assert "--no-record" in row and "--verbose" in row


def test_ci_runs_the_readmes_test_command_and_then_the_slow_tests() -> None:
    section = README.split("Install and run the tests", 1)[1]
    command = section.split("```\n", 2)[1].strip()
    assert command.startswith("python3 -m venv .venv") and command.endswith('pytest -q -n auto -m "not slow"')
    lines = [line for line in (ROOT / ".ci" / "run").read_text().splitlines() if line and not line.startswith("#")]
    at = lines.index(command)                       # verbatim, as CI runs it
    assert lines[at + 1] == ".venv/bin/python -m pytest -q -n auto -m slow"
