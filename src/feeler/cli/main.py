"""Argument parsing and dispatch for the ``feeler`` command.

Only the standard library is imported when this module loads, and :func:`main` imports only
the module of the command it runs (:data:`COMMANDS`): ``feeler --version`` and ``feeler
--help`` import none (the list of commands and their summaries is in :data:`COMMANDS`), and a
command's module is imported inside :func:`main`, where Ctrl-C ends the command with one line
instead of a traceback. A command's module builds its parser from the standard library and
:mod:`feeler.cli.names` alone (``feeler COMMAND --help`` imports no numpy, scikit-learn, scipy
or numba; ``tests/cli/test_help.py`` checks it); what the command computes with is imported
when it runs.

Every error ends the same way: one line ``feeler: error: …`` on stderr and exit status 2 —
bad options (argparse), bad input (:class:`~feeler.errors.FeelerError`) and files that cannot
be read or written (:class:`OSError`, named by its path). Output paths are checked before a
command computes anything (the ``output_files`` and ``output_dirs`` each command declares).
"""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
import warnings
from collections.abc import Sequence

from feeler import __version__
from feeler.errors import FeelerError

__all__ = ["COMMANDS", "HelpFormatter", "Parser", "build_parser", "main"]

#: Exit statuses: success, a lost robot (``sim contour``), bad input, Ctrl-C.
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Help that keeps the examples' lines and shows every option's default.

    ``(default: …)`` is appended unless the help already names its default or there is
    none to show (``None``, a flag's ``False``).
    """

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = action.help or ""
        if (
            "default" in text
            or action.default is None
            or action.default is False
            or action.default == argparse.SUPPRESS
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are the one line ``feeler: error: …``."""

    def __init__(self, *args, **kwargs) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # type: ignore[override]
        self.print_usage(sys.stderr)
        where = self.prog.removeprefix("feeler").strip()
        self.exit(EXIT_USAGE, f"feeler: error: {f'{where}: ' if where else ''}{message}\n")


#: Every command: the module of :mod:`feeler.cli` that registers it, and its one-line
#: summary (as its ``register`` gives it; ``tests/cli/test_help.py`` checks they agree).
COMMANDS: dict[str, tuple[str, str]] = {
    "reproduce": ("reproduce", "reproduce a paper's experiments and write a report"),
    "dataset": ("data", "make, inspect or convert datasets"),
    "features": ("data", "export one row of features per window as CSV"),
    "evaluate": ("learn", "repeated train/test evaluation of a model on a dataset"),
    "train": ("learn", "train a model on a whole dataset and save it (.skops)"),
    "classify": ("learn", "classify the windows of a recording with a saved model"),
    "sim": ("sim", "simulations with plots and metrics"),
    "whisker": ("whisker", "whisker experiments (CrunchBot, TAROS 2011)"),
    "cluster": ("cluster", "cluster a sequence of windows without labels and score it "
                "against the truth"),
    "live": ("live", "classify a sensor stream in real time (ring, workers, hub, robot)"),
    "results": ("results", "rebuild the records behind the README's numbers, then its result "
                "blocks"),
}


def _command_of(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names (its first word that is not an option), if it is one."""
    word = next((a for a in argv if not a.startswith("-")), None)
    return word if word in COMMANDS else None


def build_parser(commands: Sequence[str] | None = None) -> argparse.ArgumentParser:
    """The ``feeler`` parser.

    Parameters
    ----------
    commands : sequence of str, optional
        The commands to define in full (importing their modules); the others are listed by
        name and summary only. Default: every command.
    """
    import importlib

    parser = Parser(
        prog="feeler",
        description="Tactile terrain sensing for mobile robots: rod and whisker signals to terrain "
        "classes, contact distances, poses and motion commands.",
        epilog="example:\n  feeler reproduce all --out report\n\n"
        "'feeler COMMAND --help' describes a command, its options and its output files.",
    )
    parser.add_argument("--version", action="version", version=f"feeler {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more log output (-vv: debug; also shows the traceback of an "
                        "internal error)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    full = set(COMMANDS) if commands is None else set(commands)
    modules = {COMMANDS[c][0] for c in full}
    for name, (module, summary) in COMMANDS.items():
        if module in modules:  # registers every command of the module, in its order
            importlib.import_module(f"feeler.cli.{module}").register(sub)
            modules.discard(module)
        elif name not in sub.choices:
            sub.add_parser(name, help=summary)
    return parser


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse unwritable output paths before the command computes anything."""
    from feeler._files import check_output_dir, check_output_file

    for name in getattr(args, "output_files", ()):
        path = getattr(args, name, None)
        if path is not None and path != "-":
            check_output_file(path)
    for name in getattr(args, "output_dirs", ()):
        path = getattr(args, name, None)
        if path is not None:
            check_output_dir(path)


def _os_message(exc: OSError) -> str:
    """``path: reason`` of an OSError (both paths of a failed rename)."""
    reason = exc.strerror or str(exc)
    if exc.filename is None:
        return reason
    if exc.filename2 is not None:
        return f"{exc.filename} -> {exc.filename2}: {reason}"
    return f"{exc.filename}: {reason}"


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """feeler's own warnings (:class:`~feeler.errors.DataWarning`,
    :class:`~feeler.errors.FitWarning`) as one line ``feeler: warning: …``; any other warning
    as Python shows it."""
    from feeler.errors import DataWarning, FitWarning

    if issubclass(category, DataWarning | FitWarning):
        print(f"feeler: warning: {message}", file=sys.stderr if file is None else file)
        return
    _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


_PYTHON_SHOWWARNING = warnings.showwarning


def _fail(message: str) -> int:
    print(f"feeler: error: {message}", file=sys.stderr)
    return EXIT_USAGE


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``feeler`` command; returns the exit status.

    0 success, 1 a simulation that failed its goal (``sim contour`` got lost) or an internal
    error, 2 bad options, input or output paths, 130 interrupted.
    """
    args = None
    words = list(sys.argv[1:] if argv is None else argv)
    try:
        command = _command_of(words)
        parser = build_parser(() if command is None else (command,))
        args = parser.parse_args(words)
        logging.basicConfig(
            level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
            format="%(levelname)s %(name)s: %(message)s",
        )
        _check_outputs(args)
        warnings.showwarning = _show_warning
        from feeler.experiments.record import command_line

        with command_line(shlex.join(["feeler", *words])):
            return int(args.func(args) or 0)
    except SystemExit as exc:  # argparse: --help, --version (0) or a bad option (2)
        return exc.code if isinstance(exc.code, int) else EXIT_USAGE
    except FeelerError as exc:
        return _fail(str(exc))
    except BrokenPipeError:  # output piped into a command that stopped reading (head)
        sys.stderr.close()
        return 141
    except OSError as exc:
        return _fail(_os_message(exc))
    except KeyboardInterrupt:
        print("feeler: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as exc:  # a bug: one line, the traceback with -v
        if args is not None and args.verbose:
            raise
        print(f"feeler: internal error: {type(exc).__name__}: {exc} (please report it; "
              "'feeler -v …' shows the traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
