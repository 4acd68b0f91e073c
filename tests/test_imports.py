"""Import directions between pipeline stages (docs/design.md, "Packages and their imports").

Each module under ``src/feeler`` is parsed with :mod:`ast`; every feeler package it imports
must be allowed for its own package. ``feeler`` itself, ``feeler.errors`` and
``feeler._registry`` are shared base modules that any module may import (and that import only
each other). Packages that do not exist yet are skipped; a package that is not in the table
fails until it is added here and to docs/design.md.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "feeler"
BASE = {"feeler", "feeler.errors", "feeler._registry", "feeler._files", "feeler._validation",
        "feeler._numba"}
ANY = "any"

# package -> the feeler packages it may import (besides itself and the base modules)
ALLOWED: dict[str, set[str] | str] = {
    "signals": set(),
    "synth": {"signals"},
    "features": {"signals"},
    "models": {"features", "signals"},
    "evaluation": {"models", "features", "signals"},
    "body": set(),  # poses, kinematics, sensor layouts, observation types: below everything
    "world": set(),
    "sim": {"body", "world", "signals", "synth"},
    "control": {"body", "sim", "models", "features", "signals"},
    "localization": {"body", "world"},
    "runtime": {"body", "signals", "features", "models", "localization", "control"},
    "robots": {"body"},
    "experiments": {
        "signals", "synth", "features", "models", "evaluation", "body", "world", "sim",
        "control", "localization", "robots",
    },
    "reproduce": ANY,
    "viz": ANY,
    "foxglove": ANY,  # an output stage like viz: only cli imports it
    "cli": ANY,
    "__main__": {"cli"},  # python -m feeler
}


def module_name(path: Path, root: Path = SRC) -> str:
    """``src/feeler/signals/io.py`` -> ``feeler.signals.io``; ``__init__`` names its package."""
    parts = ("feeler", *path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_modules(source: str, module: str, is_package: bool = False) -> set[str]:
    """The feeler modules ``source`` (the text of ``module``) imports, anywhere in the file.

    ``from feeler import signals`` counts as importing ``feeler.signals``; relative imports
    are resolved against ``module``.
    """
    found: set[str] = set()
    package = module if is_package else module.rpartition(".")[0]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.add(target)
            found.update(f"{target}.{a.name}" for a in node.names if a.name != "*")
    return {m for m in found if m == "feeler" or m.startswith("feeler.")}


def stage(module: str) -> str | None:
    """The pipeline package a feeler module belongs to (None for the base modules)."""
    if module in BASE or module.startswith(tuple(f"{b}." for b in BASE - {"feeler"})):
        return None
    return module.split(".")[1]


def violations(module: str, imports: set[str], existing: set[str] | None = None) -> list[str]:
    """Human-readable import-direction violations of ``module``.

    ``existing`` (the real top-level names under src/feeler) lets ``from feeler import x``
    count only when ``x`` is a package or module, not a re-exported name such as
    ``__version__``.
    """
    own = stage(module)
    out = []
    for imp in sorted(imports):
        target = stage(imp)
        if target is None or target == own:
            continue
        if existing is not None and target not in existing:
            continue  # a name imported from feeler/__init__, not a package
        if own is None:
            out.append(f"{module} is a base module and must not import {imp}")
            continue
        allowed = ALLOWED.get(own)
        if allowed is None:
            out.append(f"{module}: package '{own}' is not in the import table; add it")
        elif allowed != ANY and target not in allowed:
            out.append(f"{module} imports {imp}, but {own} may import only {sorted(allowed)}")
    return out


def _top_level_names() -> set[str]:
    """Modules and packages under src/feeler that hold Python code (empty folders are skipped)."""
    names = set()
    for p in SRC.iterdir():
        if p.suffix == ".py":
            names.add(p.stem)
        elif p.is_dir() and p.name != "__pycache__" and any(p.rglob("*.py")):
            names.add(p.name)
    return names


def _modules_of(top: str) -> list[Path]:
    path = SRC / top
    return sorted(path.rglob("*.py")) if path.is_dir() else [SRC / f"{top}.py"]


EXISTING = _top_level_names()
PACKAGES = sorted(
    n for n in EXISTING
    if n not in {"__init__", "errors", "_registry", "_files", "_validation", "_numba"}
)


BASE_FILES = ["__init__", "errors", "_registry", "_files", "_validation", "_numba"]


@pytest.mark.parametrize("package", [*PACKAGES, *BASE_FILES])
def test_import_directions(package):
    problems = []
    for path in _modules_of(package):
        mod = module_name(path)
        imports = imported_modules(path.read_text(), mod, is_package=path.name == "__init__.py")
        problems += violations(mod, imports, EXISTING)
    assert not problems, "\n".join(problems)


def test_every_package_is_in_the_table():
    missing = sorted(set(PACKAGES) - set(ALLOWED))
    assert not missing, (
        f"packages without import rules: {missing} (add them here and to docs/design.md)"
    )


def test_the_layout_document_exists_and_lists_every_package():
    doc = SRC.parents[1] / "docs" / "design.md"
    text = doc.read_text(encoding="utf-8")
    unlisted = sorted(p for p in ALLOWED if f"`feeler.{p}`" not in text)
    assert not unlisted, f"{doc} does not describe the packages {unlisted}"


#: Packages that must run on a real robot or in a filter without the simulator.
NEVER_SIM = ("robots", "localization")


def sim_imports(source: str, module: str, is_package: bool = False) -> list[str]:
    """The imports of feeler.sim (absolute or relative, anywhere) in ``source``."""
    found = imported_modules(source, module, is_package)
    return sorted(m for m in found if m == "feeler.sim" or m.startswith("feeler.sim."))


@pytest.mark.parametrize("package", NEVER_SIM)
def test_robots_and_localization_never_import_the_simulator(package):
    files = _modules_of(package)
    assert files, f"no modules found under {package}"
    bad = {}
    for path in files:
        found = sim_imports(path.read_text(), module_name(path), path.name == "__init__.py")
        if found:
            bad[str(path.relative_to(SRC))] = found
    assert not bad, f"feeler.{package} must not import feeler.sim: {bad}"


@pytest.mark.parametrize("source", [
    "from feeler.sim.kinematics import wrap_angle\n",
    "import feeler.sim\n",
    "from ..sim import tactile\n",
    "from .. import sim\n",
    "def f():\n    from feeler.sim.tactile import CRUNCHBOT_LAYOUT\n",
])
def test_the_simulator_check_finds_every_form_of_import(source):
    assert sim_imports(source, "feeler.robots.create2")
    assert sim_imports(source, "feeler.localization.tables")


def test_the_simulator_check_passes_the_body_package():
    assert sim_imports("from feeler.body import wrap_angle\nfrom ..body import compose\n",
                       "feeler.robots.create2") == []


# ------------------------------------------------------------------ the checker itself


def _check(source: str, module: str, is_package: bool = False) -> list[str]:
    return violations(module, imported_modules(source, module, is_package))


@pytest.mark.parametrize(
    ("module", "source"),
    [
        ("feeler.signals.io", "from feeler.features import FeatureExtractor\n"),
        ("feeler.signals.io", "import feeler.models.classifiers as m\n"),
        ("feeler.signals.io", "from ..features import paper8\n"),
        ("feeler.signals.io", "def f():\n    from feeler import features\n"),
        ("feeler.features.sets", "from feeler import signals, evaluation\n"),
        ("feeler.models.classifiers", "from feeler.evaluation.splits import RunSplit\n"),
        ("feeler.synth.rod", "from feeler.features import paper8\n"),
        ("feeler.world.maps", "from feeler.signals import Recording\n"),
        ("feeler.localization.grid", "from feeler.models import make_model\n"),
        ("feeler.robots.create2", "from feeler.control import contour\n"),
        ("feeler.robots.create2", "from feeler.sim.kinematics import wrap_angle\n"),
        ("feeler.localization.tables", "from ..sim import tactile\n"),
        ("feeler.body.se2", "from feeler.world import World\n"),
        ("feeler.errors", "from feeler.signals import Recording\n"),
        ("feeler._files", "from feeler.signals import Recording\n"),
        ("feeler.experiments.table1", "from feeler.reproduce import report\n"),
        ("feeler.experiments.live", "from feeler.runtime import ring\n"),
        ("feeler.newstage.x", "from feeler.signals import Recording\n"),
    ],
)
def test_checker_finds_violations(module, source):
    assert _check(source, module)


@pytest.mark.parametrize(
    ("module", "source"),
    [
        ("feeler.signals.io", "import numpy as np\nfrom feeler.errors import DataError\n"),
        ("feeler.signals.io", "from feeler.signals.recording import Recording\n"),
        ("feeler.signals.io", "from .recording import Recording\nfrom . import windows\n"),
        ("feeler.features.sets", "from feeler._registry import Registry\nimport feeler\n"),
        ("feeler.features.sets", "from feeler import errors, signals\n"),
        ("feeler.evaluation.evaluate", "from feeler.models import MODELS\nimport feeler.signals\n"),
        ("feeler.control.contour", "from feeler.sim import Sim\nfrom feeler.features import x\n"),
        ("feeler.viz.figures", "from feeler.evaluation import evaluate\nimport feeler.runtime\n"),
        ("feeler.cli.main", "from feeler.reproduce import giguere2009\n"),
        ("feeler._registry", "from feeler.errors import ParameterError\n"),
        ("feeler.robots.create2", "from feeler.body import diff_drive_step_scalar\n"),
        ("feeler.localization.tables", "from ..body import CRUNCHBOT_LAYOUT\n"),
    ],
)
def test_checker_accepts_allowed_imports(module, source):
    assert _check(source, module) == []


def test_relative_imports_resolve_against_the_module():
    assert imported_modules("from ..features import paper8", "feeler.signals.io") >= {
        "feeler.features", "feeler.features.paper8"
    }
    assert "feeler.signals.io" in imported_modules("from . import io", "feeler.signals", True)
    assert module_name(SRC / "signals" / "__init__.py") == "feeler.signals"
    assert module_name(SRC / "signals" / "io.py") == "feeler.signals.io"


def test_names_from_the_feeler_root_are_not_packages():
    imports = imported_modules("from feeler import __version__", "feeler.signals.io")
    assert violations("feeler.signals.io", imports, EXISTING) == []
