"""The conformance corpus runner: every case of `spec/conformance/` on every backend.

A case is a directory with ``network.bn``, ``inputs.jsonl`` (one input object per tick)
and ``expected.jsonl`` (the golden trace, reviewed by hand when created with
``bnc step network.bn --inputs inputs.jsonl``).  Backends and their engine variants come
from the one registry, `runtime.backends.ENGINES`, and each variant is forced by name; a
backend that cannot run here is skipped with its reason.

Comparison (spec/conformance/README.md): keys and their order, ``tick``, ``rounds``,
``executable``, ``selected`` and bool / non-finite outputs exactly; floats within 1e-9
relative (backends may sum in another order).  The goldens are also checked against the
scalar oracle, so a wrong golden cannot hide behind agreeing backends.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

import bndsl
from bndsl import rules
from bndsl.runtime.backends import ENGINES, backend, check_engine, unavailable_reason
from bndsl.runtime.trace import EBN_KEYS, TRACE_KEYS, format_record
from oracle import Oracle
from oracle_ebn import EbnOracle

CORPUS = Path(__file__).resolve().parent.parent / "spec" / "conformance"
CASES = sorted(p.name for p in CORPUS.iterdir() if (p / "network.bn").exists())


def load_case(name: str):
    case = CORPUS / name
    network = bndsl.load(case / "network.bn")
    inputs = [json.loads(line) for line in (case / "inputs.jsonl").read_text().splitlines() if line.strip()]
    expected = [json.loads(line) for line in (case / "expected.jsonl").read_text().splitlines() if line.strip()]
    return network, inputs, expected


def close(a, b) -> bool:
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or isinstance(b, str):
        return a == b and type(a) is type(b)
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12)


def assert_same_trace(actual: list[dict], expected: list[dict]) -> None:
    assert len(actual) == len(expected), f"{len(actual)} ticks, expected {len(expected)}"
    for got, want in zip(actual, expected):
        where = f"tick {want['tick']}"
        assert tuple(got) == (TRACE_KEYS + EBN_KEYS if "running" in want else TRACE_KEYS), where
        for key in ("tick", "rounds", "executable", "selected", "running"):
            assert got.get(key) == want.get(key), f"{where}: {key} {got.get(key)!r} != {want.get(key)!r}"
        assert close(got["theta"], want["theta"]), f"{where}: theta"
        for field in ("activation", "outputs", "thresholds"):
            if field not in want:
                continue
            assert list(got[field]) == list(want[field]), f"{where}: {field} names"
            for name, value in want[field].items():
                assert close(got[field][name], value), f"{where}: {field}[{name}] {got[field][name]!r} != {value!r}"


def test_the_corpus_has_the_required_cases():
    assert {"chain", "conflict"} <= set(CASES)


VARIANTS = [(name, engine) for name, engines in ENGINES.items() for engine in engines]


def variant_lines(network, inputs, backend_name: str, engine: str) -> list[str] | None:
    """The trace lines of one engine variant, None when it does not exist for the case's
    rule (the written-out C loop is mkc's)."""
    reason = unavailable_reason(backend_name)
    if reason is not None:
        pytest.skip(reason)
    try:
        check_engine(backend_name, engine, network.params.rule)
    except ValueError:
        return None
    return [format_record(r) for r in backend(backend_name)(network, inputs, None, engine)]


def existing_variants(rule: str) -> list[tuple[str, str]]:
    """The engine variants that exist for ``rule`` and can run here."""
    found = []
    for backend_name, engine in VARIANTS:
        try:
            check_engine(backend_name, engine, rule)
        except ValueError:
            continue
        if unavailable_reason(backend_name) is None:
            found.append((backend_name, engine))
    return found


@pytest.mark.parametrize("backend_name, engine", VARIANTS, ids=[f"{b}-{e}" for b, e in VARIANTS])
@pytest.mark.parametrize("case", CASES)
def test_conformance(case: str, backend_name: str, engine: str):
    network, inputs, expected = load_case(case)
    lines = variant_lines(network, inputs, backend_name, engine)
    if lines is None:
        pytest.skip(f"engine `{engine}` does not exist for rule `{network.params.rule}`")
    assert_same_trace([json.loads(line) for line in lines], expected)


@pytest.mark.parametrize("case", CASES)
def test_every_engine_variant_gives_the_same_bytes(case: str):
    """Both dialects: every case run under each rule, by every variant of every backend."""
    network, inputs, _ = load_case(case)
    for rule in rules.same_kind(network.params.rule):
        ruled = dataclasses.replace(network, params=dataclasses.replace(network.params, rule=rule))
        traces = {}
        for backend_name, engine in VARIANTS:
            if unavailable_reason(backend_name) is None:
                lines = variant_lines(ruled, inputs, backend_name, engine)
                if lines is not None:
                    traces[f"{backend_name}-{engine}"] = lines
        reference = traces.get("py-compiled") or traces["py-numpy"]
        assert len(traces) >= min(2, len(existing_variants(rule)))
        for name, lines in traces.items():
            assert lines == reference, f"{rule}: {name} differs from py-compiled"


@pytest.mark.parametrize("case", CASES)
def test_golden_traces_agree_with_the_scalar_oracle(case: str):
    """Each golden against the scalar reference of its rule: `tests/oracle.py`, or
    `tests/oracle_ebn.py` (spec/semantics.md section 14) for rule ebn."""
    network, inputs, expected = load_case(case)
    ebn = rules.is_ebn(network.params.rule)
    oracle = EbnOracle(network) if ebn else Oracle(network)
    state = oracle.initial_state()
    names = [b.name for b in network.behaviors]
    for record, want in zip(inputs, expected):
        got = oracle.tick(state, record)
        assert got.rounds == want["rounds"]
        np.testing.assert_allclose(got.activation, list(want["activation"].values()), rtol=1e-9, atol=1e-12)
        assert [n for n, e in zip(names, got.executable) if e] == want["executable"]
        assert (None if got.selected is None else names[got.selected]) == want["selected"]
        if ebn:
            np.testing.assert_allclose(got.thresholds, list(want["thresholds"].values()), rtol=1e-12)
            assert [names[k] for k in got.running] == want["running"]
        else:
            assert math.isclose(got.theta, want["theta"], rel_tol=1e-12)
        for name, value in want["outputs"].items():
            mine = got.outputs[name]
            if isinstance(value, str):
                assert str(mine) == {"NaN": "nan", "Infinity": "inf", "-Infinity": "-inf"}[value]
            else:
                assert mine == value and type(mine) is type(value), name
