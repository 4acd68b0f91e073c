"""Every subcommand's ``--help``: a one-line description, an example, the defaults; and
``docs/cli.md`` lists every option of every command."""

from __future__ import annotations

import argparse
import re
from pathlib import Path

import pytest

from feeler.cli import build_parser, main
from feeler.cli.main import HelpFormatter

DOCS = Path(__file__).resolve().parents[2] / "docs" / "cli.md"


def _commands(parser, path=()):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _commands(sub, (*path, name))
    if path:
        yield " ".join(path), parser


COMMANDS = dict(_commands(build_parser()))


def _options(parser):
    return [a for a in parser._actions
            if a.option_strings and not isinstance(a, argparse._HelpAction)]


def test_every_command_is_listed():
    assert {"reproduce", "dataset synth", "dataset info", "dataset convert", "features",
            "evaluate", "train", "classify", "sim contour", "sim transition",
            "whisker distance", "cluster"} <= set(COMMANDS)


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_has_a_summary_an_example_and_the_defaults(name, capsys):
    parser = COMMANDS[name]
    assert main([*name.split(), "--help"]) == 0
    text = capsys.readouterr().out
    summary = parser.description.splitlines()[0]
    assert summary and len(summary) <= 100 and summary in text
    example = re.search(r"^examples?:\n  feeler (.+)$", text, re.MULTILINE)
    assert example, text
    assert example.group(1).startswith(name.split()[0])
    fmt = HelpFormatter(parser.prog)
    for action in _options(parser):
        assert action.help, f"{name} {action.option_strings[0]} has no help"
        shown = fmt._get_help_string(action) % {"default": action.default}
        if action.default is not None and action.default is not False:
            assert "default" in shown, f"{name} {action.option_strings[0]}: {shown}"


@pytest.mark.parametrize("name", sorted(n for n, p in COMMANDS.items() if _options(p)))
def test_docs_list_every_option(name):
    text = DOCS.read_text()
    section = re.search(rf"^## `feeler {re.escape(name)}[ `].*?(?=^## |\Z)", text,
                        re.MULTILINE | re.DOTALL)
    # commands sharing a section (train and classify) or the data options table
    shared = re.search(r"^## Data options.*?(?=^## )", text, re.MULTILINE | re.DOTALL).group(0)
    if section is None:
        section = re.search(rf"^## .*`feeler {re.escape(name)}`.*?(?=^## |\Z)", text,
                            re.MULTILINE | re.DOTALL)
    assert section, f"docs/cli.md has no section for feeler {name}"
    for action in _options(COMMANDS[name]):
        opt = max(action.option_strings, key=len)
        word = re.compile(rf"(?<![\w-]){re.escape(opt)}(?![\w-])")
        assert word.search(section.group(0)) or word.search(shared), f"{name}: {opt}"


def test_argparse_errors_are_one_feeler_error_line(capsys):
    assert main(["evaluate", "--data", "x", "--window-s", "one"]) == 2
    err = capsys.readouterr().err
    errors = [ln for ln in err.splitlines() if ln.startswith("feeler: error:")]
    assert errors == ["feeler: error: evaluate: argument --window-s: invalid float value: 'one'"]


def test_the_command_table_lists_every_command_with_its_own_summary():
    from feeler.cli.main import COMMANDS

    full = build_parser()
    (action,) = [a for a in full._actions if isinstance(a, argparse._SubParsersAction)]
    summaries = {a.dest: a.help for a in action._choices_actions}
    assert list(summaries) == list(COMMANDS)
    assert summaries == {name: summary for name, (_, summary) in COMMANDS.items()}


def test_version_and_the_command_list_import_no_command_module():
    import subprocess
    import sys

    code = ("import sys; from feeler.cli.main import main; main(['--version']); "
            "print(sorted(m for m in sys.modules if m.startswith('feeler.cli.') "
            "or m in ('numpy', 'sklearn')), file=sys.stderr)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.startswith("feeler ")
    assert out.stderr.strip() == "['feeler.cli.main']"


HEAVY = ("sklearn", "scipy", "numba", "numpy", "matplotlib", "zmq", "joblib")


def test_building_each_commands_parser_imports_no_compute_library():
    """Every ``feeler COMMAND --help`` builds only that command's parser: none of the
    libraries behind the models, features and simulators is imported (so it starts fast)."""
    import json
    import subprocess
    import sys

    code = (
        "import json, sys\nfrom feeler.cli.main import COMMANDS, build_parser\n"
        f"heavy = {HEAVY!r}\nfound = {{}}\n"
        "for name in COMMANDS:\n"
        "    before = set(sys.modules)\n"
        "    build_parser((name,))\n"
        "    found[name] = sorted(m for m in set(sys.modules) - before "
        "if m.split('.')[0] in heavy)\n"
        "print(json.dumps(found))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, check=True)
    from feeler.cli.main import COMMANDS as TOP_LEVEL

    found = json.loads(out.stdout)
    assert set(found) == set(TOP_LEVEL)
    assert {name: mods for name, mods in found.items() if mods} == {}
