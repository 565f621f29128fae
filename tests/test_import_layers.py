"""The layers import one way and no modules import each other (see `tests/import_layers.py`)."""

from __future__ import annotations

from pathlib import Path

from import_layers import violations

ROOT = Path(__file__).resolve().parent.parent
PRODUCT = {"bndsl": ROOT / "bndsl", "bndsl.runtime": ROOT / "runtime"}


def test_the_product_keeps_its_layers_and_has_no_cycles():
    found = violations(PRODUCT)
    assert not found, "\n".join(map(str, found))


def _tree(tmp_path: Path, files: dict[str, str]) -> dict[str, Path]:
    for name, text in files.items():
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return {"bndsl": tmp_path / "bndsl", "bndsl.runtime": tmp_path / "runtime"}


def test_an_import_against_the_layers_is_found(tmp_path):
    roots = _tree(tmp_path, {
        "bndsl/__init__.py": "from bndsl.runtime import agent\n",          # facade: allowed
        "bndsl/ir.py": "",
        "bndsl/checker.py": "def late():\n    from bndsl.runtime.engine import run\n",  # lazy, still wrong
        "bndsl/cli/__init__.py": "",
        "bndsl/cli/main.py": "from bndsl import ir\nimport bndsl.runtime.engine\n",      # allowed
        "bndsl/cli/helpers.py": "",
        "runtime/__init__.py": "",
        "runtime/agent.py": "",
        "runtime/engine.py": "from bndsl.cli import helpers\nfrom bndsl import ir\n",    # cli is above
    })
    found = {(v.importer, v.imported) for v in violations(roots)}
    assert found == {("bndsl.checker", "bndsl.runtime.engine"), ("bndsl.runtime.engine", "bndsl.cli.helpers")}


def test_a_cycle_is_found_even_within_one_layer(tmp_path):
    roots = _tree(tmp_path, {
        "bndsl/__init__.py": "",
        "runtime/__init__.py": "",
        "runtime/sweep.py": "from . import report\n",
        "runtime/report.py": "from .store import rows\n",
        "runtime/store.py": "def f():\n    from bndsl.runtime.sweep import x\n",
    })
    cycles = [v for v in violations(roots) if "cycle" in v.why]
    assert len(cycles) == 1
    assert "bndsl.runtime.report -> bndsl.runtime.store -> bndsl.runtime.sweep" in cycles[0].why


def test_the_language_may_not_import_the_facade(tmp_path):
    roots = _tree(tmp_path, {
        "bndsl/__init__.py": "",
        "bndsl/checker.py": "import bndsl\n",
        "runtime/__init__.py": "",
        "runtime/agent.py": "from bndsl import load\n",
    })
    found = {(v.importer, v.imported) for v in violations(roots)}
    assert found == {("bndsl.checker", "bndsl"), ("bndsl.runtime.agent", "bndsl")}
