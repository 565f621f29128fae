"""Network names cannot make generated C collide: prefixes are injective, files distinct.

The property tests check `c_prefix` against its own proof (the first odd run of
underscores in an identifier ends its prefix) on hostile names, cheaply and often; the
link tests compile pairs of real networks, the issue's reproducers and a few drawn ones,
into one program with `-Werror -pedantic`.
"""

from __future__ import annotations

import re
import subprocess

import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import bndsl
from bndsl import codegen
from bndsl.codegen.names import FILE_STEMS, c_prefix
from bndsl.runtime import c_backend

NAMES = st.text(alphabet="abAB_019xZé", min_size=1, max_size=12)
SOURCE_NAMES = st.from_regex(r"[A-Za-z_][A-Za-z0-9_]{0,20}", fullmatch=True)
WORDS = st.from_regex(r"[A-Za-z][A-Za-z0-9_]{0,12}", fullmatch=True)


def prefix_of(identifier: str) -> str:
    """The prefix an identifier ``PREFIX_word`` was built from, read as the proof does."""
    for run in re.finditer(r"_+", identifier):
        if len(run.group()) % 2:
            return identifier[: run.start()]
    raise AssertionError(f"{identifier} has no separator")


@settings(max_examples=400, deadline=None, derandomize=True)
@given(NAMES, WORDS)
def test_an_identifier_determines_its_prefix(name, word):
    prefix = c_prefix(name)
    assert re.fullmatch(r"[a-z][a-z0-9_]*", prefix) and not prefix.endswith("_")
    assert prefix not in FILE_STEMS
    assert prefix_of(f"{prefix}_{word}") == prefix
    assert prefix_of(f"{prefix}_{word}".upper()) == prefix.upper()


@settings(max_examples=400, deadline=None, derandomize=True)
@given(NAMES, NAMES)
def test_distinct_names_give_distinct_prefixes(first, second):
    if first != second:
        assert c_prefix(first) != c_prefix(second)


def test_no_prefix_spells_a_file_the_compiler_writes():
    from bndsl.codegen import cortex_m
    for file_name in ("main.c", *cortex_m.FILES):
        stem = file_name.rsplit(".", 1)[0]
        assert c_prefix(stem) != stem, file_name


def test_common_names_read_as_written():
    assert c_prefix("khepera") == "khepera"
    assert c_prefix("blocks_world") == "blocks__world"
    assert c_prefix("main") != "main" and c_prefix("Robot") != c_prefix("robot")


def network_source(name: str, behaviors: list[str]) -> str:
    body = "".join(f"behavior {b} {{ pre s add g }}\n" for b in behaviors)
    return f"network {name}\nsensor s\ngoal g = 1\ninit {{ s }}\n{body}"


def link(tmp_path, networks: list[str]) -> None:
    """Generates each source's C (with the driver for the first), compiles all of it and
    a caller of every network into one program, and runs it."""
    sources, calls = [], []
    for k, text in enumerate(networks):
        generated = codegen.generate(bndsl.loads(text), main=False)
        directory = tmp_path / f"n{k}"
        written = generated.write(directory)
        assert len(written) == len(generated.files) == 2
        sources += [str(p) for p in written if p.suffix == ".c"]
        p = generated.context.prefix
        calls.append((f'#include "{directory / (p + ".h")}"',
                      f"    {{ static {p}_state s; static {p}_inputs i; static {p}_outputs o;\n"
                      f"      {p}_init(&s); {p}_init_inputs(&i); printf(\"%d\\n\", {p}_step(&s, &i, &o)); }}"))
    main = "\n".join([*(c[0] for c in calls), "#include <stdio.h>", "int main(void)", "{",
                      *(c[1] for c in calls), "    return 0;", "}", ""])
    (tmp_path / "both.c").write_text(main)
    binary = tmp_path / "both"
    result = subprocess.run([c_backend.compiler(), *c_backend.CC_FLAGS, *sources, str(tmp_path / "both.c"),
                             "-lm", "-o", str(binary)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    winners = subprocess.run([str(binary)], capture_output=True, text=True, check=True).stdout.split()
    assert winners == ["0"] * len(networks)


needs_cc = pytest.mark.skipif(not c_backend.available(), reason="no C compiler")


@needs_cc
@pytest.mark.parametrize("pair", [
    (network_source("a", ["n_behaviors"]), network_source("a_b", ["x"])),
    (network_source("a", ["x"]), network_source("a_sizeof", ["x"])),
    (network_source("main", ["x"]), network_source("Main", ["x"])),
    (network_source("robot", ["x"]), network_source("Robot", ["x"])),
], ids=["behavior_vs_prefix", "sizeof", "main", "case"])
def test_reproducer_pairs_link(tmp_path, pair):
    link(tmp_path, list(pair))


@needs_cc
@settings(max_examples=4, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(st.lists(SOURCE_NAMES, min_size=2, max_size=2, unique=True), st.lists(SOURCE_NAMES, min_size=1, max_size=3,
                                                                               unique=True))
def test_drawn_pairs_link(tmp_path_factory, names, behaviors):
    keywords = {"network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init",
                "pre", "add", "del", "do", "if", "then", "else", "and", "or", "not", "true", "false", "s", "g"}
    assume(not set(names + behaviors) & keywords)
    link(tmp_path_factory.mktemp("link"), [network_source(n, behaviors) for n in names])
