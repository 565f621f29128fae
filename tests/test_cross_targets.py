"""The generated C on other instruction sets, compilers and bare metal: the interpreter's bytes.

Every conformance case (spec/conformance/, the Khepera recording and the 55-behavior
network that fused multiply-adds used to change among them) under every rule that runs them, built
once per target as one executable (tests/cross_targets.py) and run under qemu-user for
32-bit ARM, 64-bit ARM and big-endian s390x, natively with gcc and clang at
``-std=gnu11 -O3 -march=native``, and as `bnc compile --target cortex-m` harnesses on
QEMU's Cortex-M4 and Cortex-M3 boards; every trace line must equal the interpreter's
`bnc step` line byte for byte.  Without the generated file's arithmetic guarantees the
55-behavior network's bits change on a target with fused multiply-add, which shows
what the guarantees hold.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

import bndsl
from bndsl import codegen, rules
from bndsl.runtime.trace import format_record, run_trace
from cross_targets import (BARE_METAL_TARGETS, HOST_TARGETS, LINUX_TARGETS, STRICT, Case, Target, build_corpus, corpus_sources,
                           run_corpus)
from example_files import has_c_engine
from test_conformance import CASES, CORPUS, load_case

NETWORKS = {name: bndsl.load(CORPUS / name / "network.bn") for name in CASES}
CROSS_CASES = [Case(name, NETWORKS[name], rule, CORPUS / name / "inputs.jsonl")
               for name in CASES if has_c_engine(CORPUS / name / "network.bn")
               for rule in rules.same_kind(NETWORKS[name].params.rule)]
"""Every case under each rule that can run it: the threshold-loop cases under mkc and
maes89, the ebn cases under ebn."""
GUARANTEES = re.compile(r"/\* The arithmetic this file needs.*?#endif\n(?=#if INT_MAX)", re.S)


FLOAT_CASES = [Case(name, NETWORKS[name], rule, CORPUS / name / "inputs.jsonl", "float")
               for name, rule in (("khepera_recording", "mkc"), ("conflict_maes89", "maes89"), ("ieee", "mkc"))]
"""A few cases in float (`--real float`): the Khepera recording, maes89's conflicts, and
infinities and nan in the expressions."""
FLOAT_TARGETS = (LINUX_TARGETS[2], *BARE_METAL_TARGETS)
"""Big-endian s390x, and the Cortex-M4 whose FPU has single precision only (the target
float is for) and the Cortex-M3 without an FPU (float in software)."""


def interpreter_lines(case: Case) -> list[str]:
    _, inputs, _ = load_case(case.name)
    return [format_record(record) for record in run_trace(case.network, inputs, case.rule, real=case.real)]


@pytest.fixture(scope="module")
def sources() -> dict[str, str]:
    """The corpus's C files, generated once for every target."""
    return corpus_sources(CROSS_CASES)


@pytest.fixture(scope="module")
def reference() -> dict[str, list[str]]:
    return {case.prefix: interpreter_lines(case) for case in CROSS_CASES}


def first_difference(got: list[str], want: list[str]) -> str | None:
    if len(got) != len(want):
        return f"{len(got)} lines, expected {len(want)}"
    for tick, (a, b) in enumerate(zip(got, want)):
        if a != b:
            return f"tick {tick}:\n  got  {a[:300]}\n  want {b[:300]}"
    return None


def require(target: Target) -> None:
    missing = target.missing()
    if missing:
        pytest.skip(f"{target.name}: {', '.join(missing)} not installed")


@pytest.fixture(scope="module")
def board_sources() -> dict[str, str]:
    """The corpus as Cortex-M harnesses, their inputs compiled in."""
    return corpus_sources(CROSS_CASES, bare_metal=True)


@pytest.mark.parametrize("target", FLOAT_TARGETS, ids=lambda t: t.name)
def test_float_cases_trace_the_interpreters_float_bytes(target: Target):
    """`--real float` on a big-endian target and on both Cortex-M boards: the C float
    arithmetic gives the numpy float32 engine's trace, byte for byte."""
    require(target)
    sources = corpus_sources(FLOAT_CASES, bare_metal=target.bare_metal)
    traces = run_corpus(target, build_corpus(target, sources), FLOAT_CASES)
    wrong = {case.prefix: diff for case in FLOAT_CASES
             if (diff := first_difference(traces[case.prefix], interpreter_lines(case))) is not None}
    assert not wrong, f"{target.name} ({target.description}): " + "; ".join(f"{p}: {d}" for p, d in wrong.items())


@pytest.mark.parametrize("target", LINUX_TARGETS + HOST_TARGETS + BARE_METAL_TARGETS, ids=lambda t: t.name)
def test_every_case_traces_the_interpreters_bytes(target: Target, reference, request):
    """Bare-metal targets run `bnc compile --target cortex-m`'s harness on QEMU's MPS2
    boards, with and without an FPU (its single-precision unit leaves doubles to the
    software routines either way), linked without start files, so that any use of the
    heap would fail to link (newlib's malloc needs `_sbrk`, which nothing provides)."""
    require(target)
    sources = request.getfixturevalue("board_sources" if target.bare_metal else "sources")
    traces = run_corpus(target, build_corpus(target, sources), CROSS_CASES)
    wrong = {prefix: diff for prefix, lines in traces.items()
             if (diff := first_difference(lines, reference[prefix])) is not None}
    assert not wrong, f"{target.name} ({target.description}): " + "; ".join(f"{p}: {d}" for p, d in wrong.items())


def test_without_the_guarantees_fused_multiply_adds_change_the_bits(reference):
    """GCC's GNU modes contract `into[b] += k * a[j]` where the CPU fuses: 64-bit ARM
    always can, so with the guarantee lines cut out the 55-behavior trace differs."""
    target = LINUX_TARGETS[1]
    require(target)
    cases = [c for c in CROSS_CASES if c.name == "contraction" and c.rule == "mkc"]

    def strip(name: str, text: str) -> str:
        if name.endswith(".c") and not name.endswith(("_main.c", "dispatch.c", *codegen.DRIVER_SUPPORT)):
            text, count = GUARANTEES.subn("", text)
            assert count == 1, name
        return text

    traces = run_corpus(target, build_corpus(target, corpus_sources(cases, strip)), cases)
    assert first_difference(traces[cases[0].prefix], reference[cases[0].prefix]) is not None


@pytest.mark.parametrize("flags, message", [
    (("-mfpmath=387",), "double arithmetic in double precision"),
    (("-ffast-math",), "-ffast-math"),
    (("-ffinite-math-only",), "-ffast-math"),
])
def test_builds_that_would_change_the_arithmetic_stop_with_a_message(flags, message, tmp_path: Path):
    target = HOST_TARGETS[0]
    require(target)
    case = next(c for c in CROSS_CASES if c.name == "khepera")
    files = codegen.generate(case.network).write(tmp_path)
    source = next(str(p) for p in files if p.suffix == ".c")
    result = subprocess.run([target.cc, "-std=c99", *STRICT, *flags, "-c", source, "-o", str(tmp_path / "x.o")],
                            capture_output=True, text=True)
    assert result.returncode != 0 and message in result.stderr


def test_the_summary_line_names_each_skipped_target_and_what_it_lacks(monkeypatch):
    import cross_targets
    which = cross_targets.shutil.which
    monkeypatch.setattr(cross_targets.shutil, "which",
                        lambda tool: None if tool in {"qemu-s390x", "clang"} else which(tool))
    line = cross_targets.summary()
    assert "\n" not in line and line.startswith("cross targets skipped: ")
    assert "s390x (no qemu-s390x)" in line and "clang-native (no clang)" in line


def test_bnc_compile_target_cortex_m_writes_the_harness_and_checks_its_inputs(tmp_path: Path, capsys):
    from bndsl.cli.main import main

    chain = str(CORPUS / "chain" / "network.bn")
    out = tmp_path / "out"
    assert main(["compile", chain, "-o", str(out), "--target", "cortex-m",
                 "--inputs", str(CORPUS / "chain" / "inputs.jsonl")]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["chain.c", "chain.h", "cortex_m.ld", "cortex_m_startup.c",
                                                      "harness.c"]
    harness = (out / "harness.c").read_text()
    assert "#define HARNESS_TICKS 4\n" in harness and "harness_counts" in harness   # chain sets its `start`
    assert main(["compile", chain, "-o", str(tmp_path / "zeros"), "--target", "cortex-m"]) == 0
    assert "#define HARNESS_TICKS 1\n" in (tmp_path / "zeros" / "harness.c").read_text()
    capsys.readouterr()
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"nonsense": 1}\n')
    assert main(["compile", chain, "-o", str(tmp_path / "bad"), "--target", "cortex-m", "--inputs", str(bad)]) == 1
    assert main(["compile", chain, "-o", str(tmp_path / "host"), "--inputs", str(bad)]) == 2
    errors = capsys.readouterr().err.splitlines()
    assert errors == [f"bnc: error: {bad}:1: unknown input `nonsense`",
                      "bnc: error: --inputs is the harness's input table: it needs --target cortex-m"]
