"""The diagnostics corpus: small bad programs in `tests/diagnostics/`, expectations inside.

Each `NNN_short_name.bn` lists, in header comments, every diagnostic the front end must
report for it, one per line: ``# expect: error BN0104 5:12`` (severity, code, line:col).
The runner asserts the exact multiset of (severity, code, line, col), so a missing
diagnostic, an extra one (a cascade) and a moved position all fail, and that `bnc check`
prints the same diagnostics in the documented format and exits 1 when an error is
expected, 0 when only warnings are (Crafting Interpreters' test corpus, with codes).

``# xfail: reason`` marks a known front-end bug, reported in /work/team/requests.md; the
test then xfails strictly, so fixing the bug makes it fail until the line is removed.
A directory named ``*.bn`` stands for a path that is not a readable file; its
expectations live in ``expect.txt`` inside it.

The meta tests keep the corpus, the checker and `spec/diagnostics.md` in step: every code
the front end can emit has a corpus program and a section in the document.
"""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from bndsl import check_file
from bndsl.catalogue import CATALOGUE
from bndsl.cli.main import main

ROOT = Path(__file__).resolve().parent.parent
CORPUS = Path(__file__).resolve().parent / "diagnostics"
SPEC = ROOT / "spec" / "diagnostics.md"

EXPECT = re.compile(r"^# expect: (error|warning) (BN\d{4}) (\d+):(\d+)\s*$")
XFAIL = re.compile(r"^# xfail: (.+?)\s*$")
RENDERED = re.compile(r"^(?P<file>.+?):(?P<line>\d+):(?P<col>\d+): (?P<sev>error|warning)\[(?P<code>BN\d{4})\]: \S.*$")
CODE_LITERAL = re.compile(r"""["'](BN\d{4})["']""")
FILE_NAME = re.compile(r"^(\d{3})_[a-z0-9_]+\.bn$")

Expectation = tuple[str, str, int, int]


def corpus_files() -> list[Path]:
    return sorted(CORPUS.glob("*.bn"))


def header_text(path: Path) -> str:
    """The text the expectations are read from (bytes decoded leniently: one corpus
    file is deliberately not UTF-8)."""
    if path.is_dir():
        return (path / "expect.txt").read_text(encoding="utf-8")
    return path.read_bytes().decode("utf-8", errors="replace")


def expectations(path: Path) -> Counter[Expectation]:
    found = Counter()
    for line in header_text(path).splitlines():
        match = EXPECT.match(line)
        if match:
            found[(match[1], match[2], int(match[3]), int(match[4]))] += 1
    return found


def xfail_reason(path: Path) -> str | None:
    for line in header_text(path).splitlines():
        match = XFAIL.match(line)
        if match:
            return match[1]
    return None


def _params():
    for path in corpus_files():
        reason = xfail_reason(path)
        marks = [pytest.mark.xfail(strict=True, reason=reason)] if reason else []
        yield pytest.param(path, id=path.stem, marks=marks)


def _show(items: Counter[Expectation]) -> str:
    return "\n".join(f"  {sev} {code} {line}:{col}" + (f" (x{n})" if n > 1 else "")
                     for (sev, code, line, col), n in sorted(items.items())) or "  (none)"


@pytest.mark.parametrize("path", list(_params()))
def test_corpus_program(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    want = expectations(path)
    assert want, f"{path.name} has no `# expect:` lines"

    network, diagnostics, _source = check_file(path)
    got = Counter((d.severity, d.code, d.span.line, d.span.col) for d in diagnostics)
    assert got == want, (f"{path.name}\nexpected:\n{_show(want)}\nreported:\n{_show(got)}\n"
                         + "\n".join(f"  {d.code} {d.span.line}:{d.span.col} {d.message}" for d in diagnostics))
    has_errors = any(sev == "error" for sev, *_ in want)
    assert (network is None) == has_errors

    status = main(["check", str(path)])
    captured = capsys.readouterr()
    assert status == (1 if has_errors else 0)
    assert "Traceback" not in captured.err
    rendered = Counter()
    for line in captured.err.splitlines():
        match = RENDERED.match(line)
        if match:
            assert match["file"] == str(path)
            rendered[(match["sev"], match["code"], int(match["line"]), int(match["col"]))] += 1
    assert rendered == want, f"`bnc check` printed:\n{captured.err}"


def test_corpus_is_large_and_well_named() -> None:
    files = corpus_files()
    assert len(files) >= 45
    numbers = []
    for path in files:
        match = FILE_NAME.match(path.name)
        assert match, f"{path.name}: corpus files are named NNN_short_name.bn"
        numbers.append(match[1])
    duplicates = [n for n, count in Counter(numbers).items() if count > 1]
    assert not duplicates, f"corpus numbers used twice: {duplicates}"


def source_codes() -> dict[str, set[Path]]:
    """Every diagnostic code written as a string literal in `bndsl/`, with its files."""
    codes: dict[str, set[Path]] = {}
    for path in (ROOT / "bndsl").rglob("*.py"):
        for code in CODE_LITERAL.findall(path.read_text(encoding="utf-8")):
            codes.setdefault(code, set()).add(path.relative_to(ROOT))
    return codes


FRONT_END_COMMANDS = {"check.py", "graph.py", "fmt.py", "_load.py"}


def front_end_codes() -> set[str]:
    """Codes that `bnc check` itself can emit: those of the top-level `bndsl` modules
    (parser, checker, loaders) and of the check/graph/fmt commands.  Codes of other
    stages (a code generator, runtime commands) must be documented, but no `.bn` file
    given to `bnc check` can reach them."""
    def is_front_end(path: Path) -> bool:
        parts = path.parts[1:]          # below bndsl/
        return len(parts) == 1 or (parts[0] == "commands" and parts[-1] in FRONT_END_COMMANDS)

    return {code for code, files in source_codes().items() if any(is_front_end(f) for f in files)}


def corpus_codes(include_xfail: bool) -> set[str]:
    codes = set()
    for path in corpus_files():
        if include_xfail or xfail_reason(path) is None:
            codes |= {code for _sev, code, _line, _col in expectations(path)}
    return codes


def test_front_end_has_codes() -> None:
    # guards the meta tests below against a regex that silently matches nothing
    assert {"BN0001", "BN0104", "BN1001"} <= front_end_codes()


def test_every_front_end_code_has_a_passing_corpus_program() -> None:
    missing = front_end_codes() - corpus_codes(include_xfail=False)
    assert not missing, f"codes without a (non-xfail) corpus program: {sorted(missing)}"


def test_corpus_expects_only_real_codes() -> None:
    unknown = corpus_codes(include_xfail=True) - set(source_codes())
    assert not unknown, f"corpus expects codes the front end never emits: {sorted(unknown)}"


def test_every_code_is_documented() -> None:
    documented = set(re.findall(r"^## (BN\d{4})\b", SPEC.read_text(encoding="utf-8"), re.MULTILINE))
    missing = set(source_codes()) - documented
    assert not missing, f"codes missing from spec/diagnostics.md: {sorted(missing)}"
    stale = documented - set(source_codes())
    assert not stale, f"spec/diagnostics.md documents codes nothing emits: {sorted(stale)}"


def test_spec_diagnostics_is_generated_from_the_corpus() -> None:
    """The document shows real messages: it must be what the generator writes today."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("render_spec", CORPUS / "render_spec.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert set(CATALOGUE) == set(source_codes()), "bndsl/catalogue.py lacks or has extra codes"
    assert set(module.EXAMPLES) <= set(CATALOGUE)
    for names in module.EXAMPLES.values():
        assert all((CORPUS / f"{name}.bn").is_file() for name in names), names
    assert SPEC.read_text(encoding="utf-8") == module.render(), (
        "spec/diagnostics.md is stale: run `.venv/bin/python tests/diagnostics/render_spec.py > spec/diagnostics.md`")
