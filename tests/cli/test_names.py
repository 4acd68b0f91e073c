"""The command line's copies of registry names and config defaults match the real ones."""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Mapping

import pytest

from feeler._registry import Registry
from feeler.cli.names import DEFAULTS, NAMES, PAPER_TABLE2_TRAIN_S, defaults_of, names_of


def _resolve(key: str):
    module, _, attr = key.partition(":")
    return getattr(importlib.import_module(module), attr)


@pytest.mark.parametrize("key", sorted(NAMES))
def test_names_match_the_registry_or_constant(key):
    real = _resolve(key)
    if isinstance(real, Registry):
        expected = tuple(real.names())
    elif isinstance(real, Mapping):
        expected = tuple(real)
    else:
        expected = tuple(real)
    assert names_of(key) == expected


@pytest.mark.parametrize("key", sorted(DEFAULTS))
def test_defaults_match_the_config(key):
    config = _resolve(key)()
    assert dataclasses.is_dataclass(config)
    shown = defaults_of(key)
    for field, value in DEFAULTS[key].items():
        assert getattr(config, field) == value, field
        assert getattr(shown, field) == value


def test_paper_table2_pairs_and_training_times():
    from feeler.experiments.transition import PAPER_TABLE2

    assert PAPER_TABLE2_TRAIN_S == {pair: v["train_s"] for pair, v in PAPER_TABLE2.items()}

