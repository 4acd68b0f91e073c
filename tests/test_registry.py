"""The name -> object registry behind feature sets, models and the CLI's choices."""

import pytest

from feeler._registry import Registry
from feeler.errors import FeelerError, ParameterError


@pytest.fixture
def shapes():
    reg = Registry("shape")

    @reg.register("square")
    def square(x):
        return x * x

    reg.add("cube", lambda x: x**3)
    return reg


def test_register_returns_the_object_and_get_finds_it(shapes):
    assert shapes.get("square")(3) == 9
    assert shapes.get("cube")(2) == 8
    sentinel = object()
    assert shapes.register("point")(sentinel) is sentinel
    assert shapes.get("point") is sentinel


def test_names_are_sorted_and_the_mapping_protocol(shapes):
    assert shapes.names() == ["cube", "square"]
    assert list(shapes) == ["cube", "square"]
    assert len(shapes) == 2
    assert "square" in shapes and "circle" not in shapes


def test_unknown_name_lists_the_valid_ones(shapes):
    message = r"^unknown shape 'circle'; valid names: cube, square$"
    with pytest.raises(ParameterError, match=message):
        shapes.get("circle")
    with pytest.raises(ParameterError, match=r"unknown model 'x'; valid names: $"):
        Registry("model").get("x")


def test_duplicates_are_refused_and_the_first_is_kept(shapes):
    with pytest.raises(ParameterError, match="shape 'square' is already registered"):
        shapes.add("square", abs)
    with pytest.raises(ParameterError, match="shape 'cube' is already registered"):
        shapes.register("cube")(abs)
    assert shapes.get("square")(4) == 16


def test_errors_are_feeler_errors_and_value_errors(shapes):
    with pytest.raises(FeelerError):
        shapes.get("circle")
    with pytest.raises(ValueError):
        shapes.get("circle")
