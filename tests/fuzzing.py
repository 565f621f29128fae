"""Mutants of the shipped examples and the checks every command must pass on them.

A mutant is an example with one to three edits, at token level (delete, repeat, swap,
or replace a token by a word of the language, another token of the file, or an extreme
number) or at character level (delete, insert or replace one character, hostile ones
included: NUL, ESC, NEL, CR, a byte-order mark, quotes).  `check_front_end` runs `bnc
check` and `bnc fmt` on any mutant and `bnc step` on those that check; `check_backends`
compiles a valid mutant to C and compares the C trace with the interpreter's.  Used by
`tests/test_fuzz.py` (a few hundred cases in `make test`, minutes in `make fuzz`).
"""

from __future__ import annotations

import contextlib
import io
import json
import re
import subprocess
from pathlib import Path

from hypothesis import strategies as st

from bndsl import check_file
from bndsl.cli.main import main
from bndsl.diagnostics import source_lines
from bndsl.runtime import c_backend

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = {p.name: p.read_text(encoding="utf-8") for p in sorted((ROOT / "examples").glob("*.bn"))
            if p.name != "broken.bn"}

TOKEN = re.compile(r"#[^\n]*|[A-Za-z_][A-Za-z0-9_]*|\d+(?:\.\d*)?(?:[eE][+-]?\d+)?|\.\d+|[<>=!]=|\s+|.", re.S)
WORDS = ("network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init",
         "pre", "add", "del", "do", "if", "then", "else", "and", "or", "not", "true", "false", "real", "bool",
         "min", "max", "sum", "abs", "any", "all", "phi", "gamma", "delta", "theta", "pi", "max_rounds", "rule",
         "maes89", "breadth", "depth", "score", "paper", "=", "==", "<", "+", "-", "*", "/", ":", ",", ";",
         "{", "}", "[", "]", "(", ")", "\n", "main", "a_b", "n_behaviors", "sizeof")
NUMBERS = ("0", "1", "2", "-1", "0.5", "1e6", "1e308", "1e-300", "1e308*10", "2147483648",
           "9223372036854775808", "16", "32", "33", "10000", "10001", "0.0")
MILD_NUMBERS = ("0", "1", "2", "3", "0.5", "0.25", "7", "100", "1e3", "1e6", "1e-6")
CHARACTERS = "aZ_09 {}()=;,#.\t\n\r\x00\x1b\x85\ufeff\u2028é\"'$@"


def tokens(text: str) -> list[str]:
    return TOKEN.findall(text)


@st.composite
def mutants(draw, benign: bool = False) -> str:
    """An example with one to three edits; ``benign`` edits only numbers (to ordinary
    ones and to the bounds of the settings) and comparison and sign operators, which
    keeps most mutants valid (for the backend comparison)."""
    text = EXAMPLES[draw(st.sampled_from(sorted(EXAMPLES)))]
    for _ in range(draw(st.integers(1, 3))):
        parts = tokens(text)
        if benign:
            spots = [i for i, t in enumerate(parts) if t[0].isdigit() or t in ("<", ">", "<=", ">=", "+", "-")]
            if not spots:
                break
            i = draw(st.sampled_from(spots))
            choices = MILD_NUMBERS if parts[i][0].isdigit() else ("<", ">", "<=", ">=", "+", "-")
            parts[i] = draw(st.sampled_from(choices))
            text = "".join(parts)
            continue
        kind = draw(st.sampled_from(["delete", "repeat", "swap", "word", "token", "number", "char"]))
        if kind == "char":
            at = draw(st.integers(0, len(text)))
            edit = draw(st.sampled_from(["delete", "insert", "replace"]))
            char = draw(st.sampled_from(CHARACTERS))
            text = (text[:at] + (char if edit != "delete" else "")
                    + text[at + (edit != "insert"):])
            continue
        spots = [i for i, t in enumerate(parts) if not t.isspace()]
        i = draw(st.sampled_from(spots))
        if kind == "delete":
            parts[i] = ""
        elif kind == "repeat":
            parts[i] = parts[i] + " " + parts[i]
        elif kind == "swap":
            j = spots[min(spots.index(i) + 1, len(spots) - 1)]
            parts[i], parts[j] = parts[j], parts[i]
        elif kind == "word":
            parts[i] = draw(st.sampled_from(WORDS))
        elif kind == "token":
            parts[i] = parts[draw(st.sampled_from(spots))]
        else:
            parts[i] = draw(st.sampled_from(NUMBERS))
        text = "".join(parts)
    return text


def bnc(*argv: str) -> tuple[int, str, str]:
    """`bnc ARGV` in-process: an exception escaping it fails the caller, as a traceback
    would fail a user."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    assert "Traceback" not in out.getvalue() + err.getvalue()
    return status, out.getvalue(), err.getvalue()


def input_records(network, ticks: int) -> list[dict]:
    """Deterministic inputs for ``network``: values that move, cross 0 and repeat."""
    records = []
    for tick in range(ticks):
        record = {}
        for k, item in enumerate(network.inputs):
            def value(j: int):
                if item.type.base == "bool":
                    return (tick + j + k) % 2 == 0
                return [0.0, 1.5, -2.0, 750.0, 0.25][(tick + j + k) % 5]
            record[item.name] = [value(j) for j in range(item.type.size)] if item.type.size else value(0)
        records.append(record)
    return records


def assert_located(text: str, diagnostics) -> None:
    """Every diagnostic (and its note) points at a character of the file, or just after
    the end of a line."""
    lines = source_lines(text)
    for diagnostic in diagnostics:
        for span in (diagnostic.span, diagnostic.secondary):
            if span is None:
                continue
            assert 1 <= span.line <= len(lines), (diagnostic, len(lines))
            assert 1 <= span.col <= len(lines[span.line - 1]) + 1, (diagnostic, lines[span.line - 1])


def check_front_end(text: str, directory: Path, ticks: int = 3):
    """check, fmt and (when valid) step on ``text``; returns the network or None."""
    path = directory / "mutant.bn"
    path.write_text(text, encoding="utf-8", newline="")
    network, diagnostics, source = check_file(path)
    if source is not None:
        assert_located(source, diagnostics)
    status, _out, _err = bnc("check", str(path))
    assert status == (0 if network is not None else 1)
    status, formatted, _err = bnc("fmt", str(path))
    assert status in (0, 1)
    if network is None:
        return None
    assert status == 0
    again = directory / "formatted.bn"
    again.write_text(formatted, encoding="utf-8")
    reformatted_network, more, _ = check_file(again)
    assert reformatted_network is not None, more
    assert bnc("fmt", str(again))[1] == formatted, "fmt is not idempotent"
    inputs = directory / "inputs.jsonl"
    inputs.write_text("".join(json.dumps(r) + "\n" for r in input_records(network, ticks)))
    status, trace, err = bnc("step", str(path), "--inputs", str(inputs))
    assert status == 0, err
    assert bnc("step", str(again), "--inputs", str(inputs))[1] == trace, "fmt changed the trace"
    return network


def check_backends(text: str, directory: Path, ticks: int = 5) -> bool:
    """For a valid ``text``: the C (library and driver) builds with `-Werror -pedantic`
    and traces like the interpreter.  False when the mutant does not check."""
    path = directory / "mutant.bn"
    path.write_text(text, encoding="utf-8")
    network, _diagnostics, _source = check_file(path)
    if network is None:
        return False
    inputs = directory / "inputs.jsonl"
    inputs.write_text("".join(json.dumps(r) + "\n" for r in input_records(network, ticks)))
    status, python_trace, err = bnc("step", str(path), "--inputs", str(inputs))
    assert status == 0, err
    status, c_trace, err = bnc("step", str(path), "--inputs", str(inputs), "--backend", "c")
    assert status == 0, err
    assert c_trace == python_trace, "the C trace differs from the interpreter's"
    out = directory / "c"
    assert bnc("compile", str(path), "--main", "-o", str(out))[0] == 0
    result = subprocess.run([c_backend.compiler(), *c_backend.CC_FLAGS, *map(str, sorted(out.glob("*.c"))), "-lm",
                             "-o", str(out / "driver")], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    driven = subprocess.run([str(out / "driver"), str(inputs)], capture_output=True, text=True)
    # `bnc step` opens with the trace's header record; the driver prints the tick lines only.
    ticks_only = "".join(python_trace.splitlines(keepends=True)[1:])
    assert driven.returncode == 0 and driven.stdout == ticks_only, driven.stderr
    return True
