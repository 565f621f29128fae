"""The standing fuzz test: mutants of the shipped examples through check, fmt, step and C.

For every mutant (`tests/fuzzing.py`): no command raises (no traceback), every
diagnostic points inside the file, a mutant that checks is formatted to a program that
checks, formats the same again and traces the same; for a sample of valid mutants the
generated C (library and driver) builds with `-Werror -pedantic` and its trace equals
the interpreter's byte for byte.

In `make test` the runs are short and derandomized (the same cases every time).
`make fuzz` sets ``FUZZ_SECONDS``: each test then runs fresh random cases, batch after
batch, until its share of the time is spent, and prints how many it ran.
"""

from __future__ import annotations

import os
import time

import pytest
from hypothesis import HealthCheck, given, seed, settings

from bndsl.runtime import c_backend
from fuzzing import check_backends, check_front_end, mutants

FUZZ_SECONDS = float(os.environ.get("FUZZ_SECONDS", "0"))
QUICK = dict(derandomize=True, database=None, deadline=None,
             suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                    HealthCheck.function_scoped_fixture])


def front_end_test(examples: int, derandomize: bool):
    @settings(max_examples=examples, **{**QUICK, "derandomize": derandomize})
    @given(mutants())
    def test(tmp_path_factory, text):
        test.cases += 1
        check_front_end(text, tmp_path_factory.mktemp("fuzz"))
    test.cases = 0
    return test


def backend_test(examples: int, derandomize: bool):
    @settings(max_examples=examples, **{**QUICK, "derandomize": derandomize})
    @given(mutants(benign=True))
    def test(tmp_path_factory, text):
        test.cases += 1
        test.valid += check_backends(text, tmp_path_factory.mktemp("fuzz"))
    test.cases = test.valid = 0
    return test


def test_mutants_through_the_front_end(tmp_path_factory):
    if FUZZ_SECONDS:
        run_for(front_end_test(50, derandomize=False), tmp_path_factory, 0.6, "front end (check, fmt, step)")
    else:
        front_end_test(150, derandomize=True)(tmp_path_factory)


@pytest.mark.skipif(not c_backend.available(), reason="no C compiler")
def test_valid_mutants_in_c_trace_like_the_interpreter(tmp_path_factory):
    if FUZZ_SECONDS:
        run_for(backend_test(5, derandomize=False), tmp_path_factory, 0.4, "backends (C build, py = C)")
    else:
        test = backend_test(4, derandomize=True)
        test(tmp_path_factory)
        assert test.valid >= 1, "no mutant checked: the backend comparison compared nothing"


def run_for(test, tmp_path_factory, share: float, label: str) -> None:
    """``test`` with fresh random cases, batch after batch (one seed each), until
    ``share`` of `FUZZ_SECONDS` has passed; prints how many cases ran."""
    deadline = time.monotonic() + FUZZ_SECONDS * share
    batch = 0
    while time.monotonic() < deadline:
        seed(batch)(test)(tmp_path_factory)
        batch += 1
    print(f"\n{label}: {test.cases} cases in {FUZZ_SECONDS * share:.0f} s ({batch} batches)")
