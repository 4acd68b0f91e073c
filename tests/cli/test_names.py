"""The command line's copies of registry names and config defaults match the real ones.

The real values are read in a fresh interpreter: what feeler's own modules register, not
what an earlier test or doctest added to a registry in this one.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from feeler.cli.names import DEFAULTS, NAMES, PAPER_TABLE2_TRAIN_S, defaults_of, names_of

_REAL = """
import dataclasses, importlib, json
from collections.abc import Mapping
from feeler._registry import Registry
from feeler.cli.names import DEFAULTS, NAMES
from feeler.experiments.transition import PAPER_TABLE2

def resolve(key):
    module, _, attr = key.partition(":")
    return getattr(importlib.import_module(module), attr)

names = {}
for key in NAMES:
    real = resolve(key)
    names[key] = list(real.names()) if isinstance(real, Registry) else list(real)
defaults = {}
for key, fields in DEFAULTS.items():
    config = resolve(key)()
    assert dataclasses.is_dataclass(config), key
    defaults[key] = {f: getattr(config, f) for f in fields}
table2 = [[list(pair), v["train_s"]] for pair, v in PAPER_TABLE2.items()]
print(json.dumps({"names": names, "defaults": defaults, "table2": table2}))
"""


@pytest.fixture(scope="module")
def real():
    out = subprocess.run([sys.executable, "-c", _REAL], capture_output=True, text=True,
                         timeout=300, check=True)
    return json.loads(out.stdout)


def _jsonable(value):
    return json.loads(json.dumps(value))


@pytest.mark.parametrize("key", sorted(NAMES))
def test_names_match_the_registry_or_constant(real, key):
    assert list(names_of(key)) == real["names"][key]


@pytest.mark.parametrize("key", sorted(DEFAULTS))
def test_defaults_match_the_config(real, key):
    shown = defaults_of(key)
    for field, value in DEFAULTS[key].items():
        assert _jsonable(value) == real["defaults"][key][field], field
        assert getattr(shown, field) == value


def test_paper_table2_pairs_and_training_times(real):
    assert [[list(p), t] for p, t in PAPER_TABLE2_TRAIN_S.items()] == real["table2"]
