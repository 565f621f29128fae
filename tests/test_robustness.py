"""No input ever produces a Python traceback from `bnc check` (issue 2's acceptance).

Hypothesis feeds random text, token soup, random bytes, truncated and mutated versions of
the examples (to `bnc fmt` as well); fixed cases cover a 10 MB file, 10,000 broken
declarations, non-UTF-8 files, a NUL byte, a missing file, a directory, deep nesting and
a long chain of constants.  Every run must return 0 or 1 (never raise), and everything it
prints to stderr must be one of the documented line shapes: a diagnostic
``FILE:LINE:COL: error[BNxxxx]: message`` (or ``warning``), a ``note:`` line, an indented
source / caret / help line, or the summary.  The last section checks recovery: a misspelt
declaration keyword costs one error and no neighbouring declaration.  Example counts are
modest (and derandomized) so the file runs in seconds on the shared machine.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from bndsl import check_source
from example_files import VALID_EXAMPLES
from bndsl.cli.main import main
from bndsl.parser import parse

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = {path.name: path.read_text(encoding="utf-8") for path in VALID_EXAMPLES}

HEADER = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<sev>error|warning)\[BN\d{4}\]: \S.*$")
NOTE = re.compile(r"^.+?:\d+:\d+: note: .+$")
SUMMARY = re.compile(r"^.+?: (\d+ errors?, \d+ warnings?|network `\w+` is valid: .+|[\d,]+ more diagnostics? not shown .*)$")

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])

# Words and symbols of the language, so that random programs get past the lexer often.
TOKENS = (
    "network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init",
    "pre", "add", "del", "do", "if", "then", "else", "and", "or", "not", "true", "false",
    "real", "bool", "min", "max", "sum", "abs", "any", "all", "phi", "theta", "breadth", "depth",
    "a", "b", "x", "ir", "g", "s", "0", "1", "8", "2.5", "1e400", ".5",
    "=", "==", "!=", "<", "<=", ">", ">=", "+", "-", "*", "/", ":", ",", ";",
    "{", "}", "[", "]", "(", ")", "\n", "#", "@", "\t",
)


def bnc(*argv: str) -> tuple[int, str, str]:
    """Runs `bnc ARGV` in-process; any exception escaping it fails the test."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(list(argv))
    return status, out.getvalue(), err.getvalue()


def bnc_check(path: Path) -> tuple[int, str, str]:
    return bnc("check", str(path))


def assert_clean_report(path: Path, status: int, out: str, err: str, line_count: int | None = None) -> None:
    """The run ended with 0/1 and printed only documented shapes."""
    assert status in (0, 1)
    assert "Traceback" not in err and "Traceback" not in out
    headers = []
    for line in err.splitlines():
        if line.startswith("    ") or NOTE.match(line) or SUMMARY.match(line):
            continue
        match = HEADER.match(line)
        assert match, f"unexpected stderr line: {line!r}"
        assert match["file"] == str(path)
        headers.append(match)
    errors = [m for m in headers if m["sev"] == "error"]
    assert bool(errors) == (status == 1), err
    for match in headers:
        line, col = int(match["line"]), int(match["col"])
        assert line >= 1 and col >= 1
        if line_count is not None:
            assert line <= line_count + 1, f"line {line} beyond the file's {line_count} lines"


def check_text(tmp_path: Path, text: str) -> None:
    path = tmp_path / "input.bn"
    path.write_text(text, encoding="utf-8", newline="")
    status, out, err = bnc_check(path)
    assert_clean_report(path, status, out, err, line_count=len(text.splitlines()))


def check_bytes(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "input.bn"
    path.write_bytes(data)
    status, out, err = bnc_check(path)
    assert_clean_report(path, status, out, err)
    status, _out, err = bnc("fmt", "--check", str(path))
    assert status in (0, 1) and "Traceback" not in err


# --- generated inputs -------------------------------------------------------------------

token_soup = st.lists(st.sampled_from(TOKENS), max_size=60).map(" ".join)


@SETTINGS
@given(text=st.text(max_size=300))
def test_random_text(tmp_path, text):
    check_text(tmp_path, text)


@SETTINGS
@given(text=token_soup)
def test_token_soup(tmp_path, text):
    check_text(tmp_path, "network soup\n" + text)


@SETTINGS
@given(data=st.binary(max_size=300))
def test_random_bytes(tmp_path, data):
    check_bytes(tmp_path, data)


@SETTINGS
@given(name=st.sampled_from(sorted(EXAMPLES)), cut=st.floats(min_value=0, max_value=1))
def test_truncated_examples(tmp_path, name, cut):
    source = EXAMPLES[name]
    check_text(tmp_path, source[: int(len(source) * cut)])


@st.composite
def mutated_example(draw) -> str:
    """An example with a few random edits: deletions, insertions of tokens or characters,
    duplicated or swapped lines."""
    text = EXAMPLES[draw(st.sampled_from(sorted(EXAMPLES)))]
    for _ in range(draw(st.integers(1, 4))):
        kind = draw(st.sampled_from(["delete", "insert_token", "insert_char", "duplicate_line", "swap_lines"]))
        position = draw(st.integers(0, len(text)))
        if kind == "delete":
            text = text[:position] + text[position + draw(st.integers(1, 30)):]
        elif kind == "insert_token":
            text = text[:position] + " " + draw(st.sampled_from(TOKENS)) + " " + text[position:]
        elif kind == "insert_char":
            text = text[:position] + draw(st.characters()) + text[position:]
        else:
            lines = text.split("\n")
            i = draw(st.integers(0, len(lines) - 1))
            j = draw(st.integers(0, len(lines) - 1))
            if kind == "duplicate_line":
                lines.insert(j, lines[i])
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
    return text


@SETTINGS
@given(text=mutated_example())
def test_mutated_examples(tmp_path, text):
    check_text(tmp_path, text)


@SETTINGS
@given(text=st.one_of(token_soup.map(lambda t: "network soup\n" + t), mutated_example()))
def test_fmt_never_raises(tmp_path, text):
    """`bnc fmt` reads the same inputs: it formats them (0) or reports syntax errors (1)."""
    path = tmp_path / "input.bn"
    path.write_text(text, encoding="utf-8", newline="")
    status, out, err = bnc("fmt", str(path))
    assert status in (0, 1) and "Traceback" not in err
    if status == 0:
        assert out.endswith("\n") and err == ""
    else:
        assert out == "" and err.splitlines()[-1] == f"{path}: not formatted: it has syntax errors"


def test_fmt_number_too_large(tmp_path):
    """Regression (front-end report #9): `fmt` crashed on a literal beyond a double."""
    path = tmp_path / "big_number.bn"
    path.write_text("network n\nconst c = 1e400\n")
    assert bnc("fmt", str(path)) == (0, "network n\n\nconst c = 1e400\n", "")


@settings(max_examples=200, deadline=None, derandomize=True)
@given(text=st.one_of(st.text(max_size=200), token_soup, mutated_example()))
def test_check_source_never_raises(text):
    """The library entry point too: a network exactly when no error was reported."""
    network, diagnostics = check_source(text, "input.bn")
    assert (network is None) == any(d.is_error for d in diagnostics)
    for d in diagnostics:
        assert re.fullmatch(r"BN\d{4}", d.code) and d.severity in ("error", "warning")
        assert 1 <= d.span.line and 1 <= d.span.col


# --- fixed hard cases ---------------------------------------------------------------------


def test_ten_megabyte_file(tmp_path):
    """10 MB: a small network, a flood of comment lines, and a broken last declaration,
    so the recovering parser has to re-read the whole file."""
    head = "network big\ninput x : real\nsensor s = x > 1\ngoal g = x\nbehavior b { pre s add g }\n"
    filler = "# " + "lorem ipsum dolor sit amet " * 3 + "\n"
    count = 10_000_000 // len(filler)
    text = head + filler * count + "sensor t = (\n"
    assert len(text) >= 10_000_000
    path = tmp_path / "big.bn"
    path.write_text(text)
    status, out, err = bnc_check(path)
    assert_clean_report(path, status, out, err)
    last_line = head.count("\n") + count + 1
    assert status == 1
    assert f"{path}:{last_line}:13: error[BN0003]" in err


def test_ten_thousand_broken_declarations(tmp_path):
    """Every broken declaration is its own error, each at its own line (the recovery path
    at scale; it was quadratic once, front-end report #14)."""
    count = 10_000
    path = tmp_path / "broken.bn"
    path.write_text("network many\n" + "sensor s = 1 >\n" * count)
    status, out, err = bnc("check", "--max-errors", "0", str(path))
    assert_clean_report(path, status, out, err, line_count=count + 1)
    lines = [line for line in err.splitlines() if HEADER.match(line)]
    assert len(lines) == count
    assert lines[0].startswith(f"{path}:2:15: error[BN0003]")
    assert lines[-1].startswith(f"{path}:{count + 1}:15: error[BN0003]")
    status, out, err = bnc_check(path)          # by default the first 50, then a count
    assert_clean_report(path, status, out, err, line_count=count + 1)
    assert len([line for line in err.splitlines() if HEADER.match(line)]) == 50
    assert f"{path}: 9,950 more diagnostics not shown" in err and f"{path}: 10000 errors, 0 warnings" in err


@pytest.mark.parametrize("data, code", [
    (b"network x\n# caf\xe9\n", "BN0005"),                 # Latin-1
    (b"\xff\xfenetwork x\n", "BN0005"),                    # UTF-16 byte order mark
    (b"network x\nsensor s = \x00\n", "BN0002"),          # NUL byte
    (b"\xef\xbb\xbfnetwork x\n", None),                    # UTF-8 byte order mark: some code, no crash
])
def test_encodings_and_binary(tmp_path, data, code):
    path = tmp_path / "odd.bn"
    path.write_bytes(data)
    status, out, err = bnc_check(path)
    assert_clean_report(path, status, out, err)
    assert status == 1
    if code is not None:
        assert f"error[{code}]" in err


def test_missing_file_and_directory(tmp_path):
    for path in (tmp_path / "missing.bn", tmp_path):
        status, out, err = bnc_check(path)
        assert_clean_report(path, status, out, err)
        assert status == 1 and "error[BN0004]" in err


@pytest.mark.parametrize("expression", [
    " + ".join(["1"] * 1000) + " > 0",
    "not " * 1000 + "true",
    "- " * 1000 + "1 > 0",
])
def test_deeply_nested_expressions(tmp_path, expression):
    # (parentheses alone nest fine: they make no AST node)
    check_text(tmp_path, f"network deep\nsensor s = {expression}\nbehavior b {{ pre s }}\n")


def test_long_constant_chain_in_reverse_order(tmp_path):
    """Constants resolve in any order (checker._const recurses into what a constant reads)."""
    count = 1500
    lines = [f"const c{i} = c{i - 1} + 1" for i in range(count - 1, 0, -1)] + ["const c0 = 0"]
    check_text(tmp_path, "network chain\ninput d : real\n" + "\n".join(lines)
               + f"\nsensor s = d > c{count - 1}\ngoal g = d\nbehavior b {{ pre s add g }}\n")


# --- recovery from a misspelt declaration keyword -----------------------------------------

KEYWORDS = ("network", "params", "plan", "input", "output", "const", "sensor", "goal", "behavior", "init")


def _keyword_typos(keyword: str) -> list[str]:
    """One deleted letter, two adjacent letters swapped, a capital: each not a keyword."""
    typos = {keyword[:i] + keyword[i + 1:] for i in range(len(keyword))}
    typos |= {keyword[:i] + keyword[i + 1] + keyword[i] + keyword[i + 2:] for i in range(len(keyword) - 1)}
    typos.add(keyword.capitalize())
    return sorted(t for t in typos if t not in KEYWORDS and t != keyword)


KNOWN_RECOVERY_BUGS: dict[str, str] = {}  # all fixed (front-end reports #23, #24)


@pytest.mark.parametrize("keyword", [
    pytest.param(k, marks=[pytest.mark.xfail(strict=True, reason=KNOWN_RECOVERY_BUGS[k])] if k in KNOWN_RECOVERY_BUGS else [])
    for k in KEYWORDS
])
def test_misspelt_keyword_gives_one_error(keyword):
    """In every example, the first declaration of each kind with its keyword misspelt:
    exactly one error, on that line, and every other declaration still parses."""
    tried = 0
    for name, source in EXAMPLES.items():
        original = parse(source)[0].items
        lines = source.split("\n")
        number = next((i for i, line in enumerate(lines) if re.match(rf"{keyword}\b", line)), None)
        if number is None:
            continue
        for typo in _keyword_typos(keyword):
            broken = "\n".join(lines[:number] + [typo + lines[number][len(keyword):]] + lines[number + 1:])
            _network, diagnostics = check_source(broken, name)
            errors = [(d.code, d.span.line) for d in diagnostics if d.is_error]
            assert len(errors) == 1 and errors[0][1] == number + 1, (name, typo, errors)
            kept = [item for item in original if item.span.line != number + 1]
            assert list(parse(broken)[0].items) == kept, (name, typo, "a neighbouring declaration was dropped")
            tried += 1
    assert tried, f"no example declares a `{keyword}`"
