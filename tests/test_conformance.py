"""The conformance corpus runner: every case of `spec/conformance/` on every backend.

A case is a directory with ``network.bn``, ``inputs.jsonl`` (one input object per tick)
and ``expected.jsonl`` (the golden trace, reviewed by hand when created with
``bnc step network.bn --inputs inputs.jsonl``).  Backends come from the one registry,
`runtime.backends.BACKENDS`; a backend that cannot run here is skipped with its reason.

Comparison (spec/conformance/README.md): keys and their order, ``tick``, ``rounds``,
``executable``, ``selected`` and bool / non-finite outputs exactly; floats within 1e-9
relative (backends may sum in another order).  The goldens are also checked against the
scalar oracle, so a wrong golden cannot hide behind agreeing backends.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import bndsl
from bndsl.runtime.backends import BACKENDS, backend, unavailable_reason
from bndsl.runtime.trace import TRACE_KEYS
from oracle import Oracle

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
        assert tuple(got) == TRACE_KEYS, where
        for key in ("tick", "rounds", "executable", "selected"):
            assert got[key] == want[key], f"{where}: {key} {got[key]!r} != {want[key]!r}"
        assert close(got["theta"], want["theta"]), f"{where}: theta"
        for field in ("activation", "outputs"):
            assert list(got[field]) == list(want[field]), f"{where}: {field} names"
            for name, value in want[field].items():
                assert close(got[field][name], value), f"{where}: {field}[{name}] {got[field][name]!r} != {value!r}"


def test_the_corpus_has_the_required_cases():
    assert {"chain", "conflict"} <= set(CASES)


@pytest.mark.parametrize("backend_name", list(BACKENDS))
@pytest.mark.parametrize("case", CASES)
def test_conformance(case: str, backend_name: str):
    reason = unavailable_reason(backend_name)
    if reason is not None:
        pytest.skip(reason)
    network, inputs, expected = load_case(case)
    rule = None
    actual = list(backend(backend_name)(network, inputs, rule))
    assert_same_trace(actual, expected)


@pytest.mark.parametrize("case", CASES)
def test_golden_traces_agree_with_the_scalar_oracle(case: str):
    network, inputs, expected = load_case(case)
    oracle = Oracle(network)
    state = oracle.initial_state()
    names = [b.name for b in network.behaviors]
    for record, want in zip(inputs, expected):
        got = oracle.tick(state, record)
        assert got.rounds == want["rounds"]
        assert math.isclose(got.theta, want["theta"], rel_tol=1e-12)
        np.testing.assert_allclose(got.activation, list(want["activation"].values()), rtol=1e-9, atol=1e-12)
        assert [n for n, e in zip(names, got.executable) if e] == want["executable"]
        assert (None if got.selected is None else names[got.selected]) == want["selected"]
        for name, value in want["outputs"].items():
            mine = got.outputs[name]
            if isinstance(value, str):
                assert str(mine) == {"NaN": "nan", "Infinity": "inf", "-Infinity": "-inf"}[value]
            else:
                assert mine == value and type(mine) is type(value), name
