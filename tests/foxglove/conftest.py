"""Decoding Foxglove messages with Foxglove's own protobuf classes."""

import importlib

import pytest


def decode_message(schema_name: str, data: bytes):
    """A message of the ``foxglove.<Name>`` schema, parsed by foxglove-schemas-protobuf."""
    name = schema_name.split(".", 1)[1]
    cls = getattr(importlib.import_module(f"foxglove_schemas_protobuf.{name}_pb2"), name)
    msg = cls()
    msg.ParseFromString(data)
    return msg


@pytest.fixture(scope="session")
def decode():
    """:func:`decode_message` (``--import-mode=importlib`` keeps conftest out of ``import``)."""
    return decode_message
