"""The templates decide from typed facts of the `Context`: which static helpers the
expressions call, and the precision of reals; each helper is emitted exactly when called."""

from __future__ import annotations

import dataclasses
import re

import pytest

import bndsl
from bndsl import codegen
from bndsl.codegen.model import Helpers, build_context

SOURCE = """\
network helpers
input ir[4]   : real
input seen[2] : bool
input light   : real
output speed  : real = 0
sensor near = max(ir) > 0.5 or min(ir) < 0.1
sensor busy = any(seen)
goal bright = light / 500
behavior look {
    pre near
    add bright
    do { speed = sum(ir) }
}
behavior rest {
    pre busy
    do { speed = 0 }
}
"""

def test_helpers_are_named_facts_and_an_unknown_name_is_a_generator_bug() -> None:
    assert Helpers.called({"clip01", "max_array"}) == Helpers(clip01=True, max_array=True)
    assert not any(dataclasses.astuple(Helpers.called(set())))
    with pytest.raises(TypeError):
        Helpers.called({"clip02"})


@pytest.mark.parametrize("real", [None, "float"])
def test_each_helper_is_emitted_exactly_when_the_context_says_it_is_called(real) -> None:
    network = bndsl.loads(SOURCE, "helpers.bn")
    context = build_context(network, real=real)
    assert context.single_precision == (real == "float")
    text = codegen.generate(network, real=real).files[f"{context.prefix}.c"]
    for field in dataclasses.fields(Helpers):
        defined = re.search(rf"^static (inline )?\w+ {context.prefix}_{field.name}\(", text, re.M) is not None
        assert defined == getattr(context.helpers, field.name), field.name
    assert context.helpers.clip01 and context.helpers.max2 and context.helpers.any_array and context.helpers.sum_array
    assert ("binary32" in text) == (real == "float")
