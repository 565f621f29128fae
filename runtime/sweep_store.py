"""A sweep's results on disk: ``DIR/results.csv``, ``DIR/results.json`` and ``DIR/.lock``.

* ``results.csv`` — one row per finished task, appended and flushed as it finishes, so a
  killed sweep keeps every finished row (a torn last line is dropped on resume);
* ``results.json`` — the sweep's definition, the results so far and, at the end, the
  summary; rewritten atomically (temporary file + rename) at most every second or so;
* ``.lock`` — the process id of the sweep writing there, locked with ``flock`` for as
  long as that process lives, so a second writer (another sweep, a ``--resume`` started
  too early) stops at once instead of interleaving rows; the kernel drops the lock when
  its holder dies, however it dies.

When the sweep ends — completed or interrupted — both files are rewritten in task order
(setting, then trial), so their final content depends only on the definition, never on
the number of workers or on the order tasks finished in.

``--resume`` trusts nothing it reads: the stored definition must be this sweep's, and
every CSV row must be one of this sweep's tasks (a known setting, a trial in range, the
seed that trial runs with, well-formed measures, at most one row per task).  Rows that
are not are reported (`ResultStore.rejected`), left out of the rewritten files, and
their tasks run again.
"""

from __future__ import annotations

import csv
import fcntl
import io
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bndsl.runtime.execution import Task
from bndsl.runtime.sweep_definition import SweepDefinition
from bndsl.runtime.sweep_values import SweepError, format_value

RESULT_COLUMNS = ("trial", "seed", "status", "achieved", "censored", "ticks", "selections", "stop", "error")
STATUS_OK = "ok"
STATUS_FAILED = "failed"
CSV_NAME = "results.csv"
JSON_NAME = "results.json"
LOCK_NAME = ".lock"
SNAPSHOT_SECONDS = 1.0
MAX_REJECTIONS_SHOWN = 3


@dataclass
class Row:
    """One finished task, as written to the CSV and the JSON.

    An episode that ended without achieving its goal (the tick limit, a stuck robot) is
    *censored*: its ticks and selections say when it was stopped, not how long reaching
    the goal takes, so the summary leaves it out of means and counts it apart.
    """

    setting_index: int
    trial: int
    seed: int
    status: str
    achieved: bool | None = None
    ticks: int | None = None
    selections: int | None = None
    stop: str = ""
    error: str = ""

    @property
    def ok(self) -> bool:
        return self.status == STATUS_OK

    @property
    def censored(self) -> bool:
        return self.ok and not self.achieved


class DirectoryLocked(SweepError):
    """Another live process writes the sweep directory (the message names its pid)."""


class DirectoryLock:
    """An exclusive ``flock`` on ``DIR/.lock`` holding this process's id."""

    def __init__(self, directory: Path):
        self.path = directory / LOCK_NAME
        self._handle: io.TextIOWrapper | None = None

    def acquire(self) -> None:
        if self._handle is not None:
            return
        handle = open(self.path, "a+", encoding="utf-8")
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.seek(0)
            holder = handle.read().strip() or "unknown"
            handle.close()
            raise DirectoryLocked(f"--out {self.path.parent}: another bnc sweep (pid {holder}) is writing "
                                  f"there; wait for it to end or choose another directory") from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        self._handle = handle

    def release(self) -> None:
        if self._handle is not None:
            self._handle.close()          # closing the descriptor drops the flock
            self._handle = None


class ResultStore:
    """The files of one sweep (see the module docstring).

    `prepare` only reads and validates (nothing is written, so bad input leaves no trace,
    but an existing directory is locked at once); `open` creates the directory and the
    files; `add` records a row; `close` writes the final, task-ordered files and unlocks.
    """

    def __init__(self, directory: Path, definition: SweepDefinition, rows: dict[tuple[int, int], Row]):
        self.directory = directory
        self.definition = definition
        self.settings = definition.settings
        self.rows = rows
        self.rejected: list[str] = []
        """Why each CSV row that ``--resume`` did not accept was rejected ("line N: ...")."""
        self.lock = DirectoryLock(directory)
        self._csv: io.TextIOWrapper | None = None
        self._last_snapshot = 0.0
        self._snapshot_cost = 0.0

    @property
    def csv_path(self) -> Path:
        return self.directory / CSV_NAME

    @property
    def json_path(self) -> Path:
        return self.directory / JSON_NAME

    @classmethod
    def prepare(cls, directory: str | Path, definition: SweepDefinition, resume: bool) -> "ResultStore":
        """The store for ``directory``, with the rows already there when resuming."""
        directory = Path(directory)
        if str(directory) in ("", "."):
            directory = Path(".")
        if directory.exists() and not directory.is_dir():
            raise SweepError(f"--out {directory}: exists and is not a directory")
        store = cls(directory, definition, {})
        if not directory.exists():
            return store
        try:
            store.lock.acquire()
        except PermissionError:
            raise SweepError(f"--out {directory}: not writable") from None
        try:
            has_results = store.csv_path.exists() or store.json_path.exists()
            if has_results and not resume:
                raise SweepError(f"--out {directory}: already holds a sweep "
                                 f"(add --resume to finish it, or choose another directory)")
            if has_results:
                store.rows = store._read_previous()
        except BaseException:
            store.lock.release()
            raise
        return store

    def _read_previous(self) -> dict[tuple[int, int], Row]:
        try:
            stored = json.loads(self.json_path.read_text(encoding="utf-8"))["sweep"]
            if not isinstance(stored, dict):
                raise TypeError
        except (OSError, ValueError, KeyError, TypeError, RecursionError):     # RecursionError: nested too deep
            raise SweepError(f"--resume: {self.json_path} is missing or unreadable") from None
        current = json.loads(json.dumps(self.definition.as_json()))
        for key in current:
            if key == "program":
                continue                                # the same text (program_sha256) may move
            if key == "parameters" and list(stored.get(key) or {}) != list(current[key]):
                raise SweepError(f"--resume: {self.directory} holds a sweep over "
                                 f"{', '.join(stored.get(key) or {}) or 'no parameters'} (in that order), "
                                 f"not {', '.join(current[key]) or 'no parameters'}")
            if stored.get(key) != current[key]:
                what = "the program's text" if key == "program_sha256" else key
                raise SweepError(f"--resume: {self.directory} holds a different sweep ({what} differs: "
                                 f"{_short(stored.get(key))} there, {_short(current[key])} here)")
        if not self.csv_path.exists():
            return {}
        try:
            text = self.csv_path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise SweepError(f"--resume: cannot read {self.csv_path}: {exc}") from None
        if text and not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]        # the torn last line of a killed sweep
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if header is not None and tuple(header) != self.columns:
            raise SweepError(f"--resume: {self.csv_path} has other columns than this sweep's")
        index_of = {tuple(format_value(v) for v in s): i for i, s in enumerate(self.settings)}
        rows: dict[tuple[int, int], Row] = {}
        while True:
            try:
                cells = next(reader, None)
            except csv.Error as exc:                    # a field beyond the csv module's limit
                raise SweepError(f"--resume: cannot read {self.csv_path} at line {reader.line_num}: {exc}") from None
            if cells is None:
                break
            try:
                row = self._row_of(cells, index_of)
            except ValueError as exc:
                self.rejected.append(f"line {reader.line_num}: {exc}")
                continue
            if row is None:
                continue                                # a failed task: it runs again
            key = (row.setting_index, row.trial)
            if key in rows:
                self.rejected.append(f"line {reader.line_num}: a second row for trial {row.trial} "
                                     f"of the same setting")
                continue
            rows[key] = row
        return rows

    def _row_of(self, cells: list[str], index_of: dict[tuple, int]) -> Row | None:
        """The successful row of ``cells``, None for a failed task's row; ValueError saying
        why the row does not belong to this sweep."""
        if len(cells) != len(self.columns):
            raise ValueError(f"{len(cells)} cells, not {len(self.columns)}")
        count = len(self.definition.parameters)
        index = index_of.get(tuple(cells[:count]))
        if index is None:
            raise ValueError(f"the setting {', '.join(cells[:count])} is not one of this sweep's")
        record = dict(zip(RESULT_COLUMNS, cells[count:]))
        trial = _count(record["trial"], "trial")
        if trial >= self.definition.trials:
            raise ValueError(f"trial {trial} is not in 0..{self.definition.trials - 1}")
        seed = _count(record["seed"], "seed")
        if seed != self.definition.trial_seed(trial):
            raise ValueError(f"seed {seed} is not the seed of trial {trial} ({self.definition.trial_seed(trial)})")
        if record["status"] == STATUS_FAILED:
            return None
        if record["status"] != STATUS_OK:
            raise ValueError(f"status `{record['status']}` is neither {STATUS_OK} nor {STATUS_FAILED}")
        if record["achieved"] not in ("true", "false"):
            raise ValueError(f"achieved `{record['achieved']}` is neither true nor false")
        achieved = record["achieved"] == "true"
        if record["censored"] != format_value(not achieved):
            raise ValueError(f"censored `{record['censored']}` contradicts achieved `{record['achieved']}`")
        ticks, selections = _count(record["ticks"], "ticks"), _count(record["selections"], "selections")
        if ticks > self.definition.max_ticks or selections > ticks:
            raise ValueError(f"{ticks} ticks and {selections} selections do not fit --max-ticks "
                             f"{self.definition.max_ticks}")
        if not record["stop"]:
            raise ValueError("no stop reason")
        return Row(index, trial, seed, STATUS_OK, achieved, ticks, selections, record["stop"])

    def rejection_report(self) -> str | None:
        """One line on the rows ``--resume`` did not accept (the first few reasons), or None."""
        if not self.rejected:
            return None
        shown = "; ".join(self.rejected[:MAX_REJECTIONS_SHOWN])
        more = f"; and {len(self.rejected) - MAX_REJECTIONS_SHOWN} more" if len(self.rejected) > MAX_REJECTIONS_SHOWN else ""
        count = len(self.rejected)
        return (f"--resume: {count} row{'s' if count != 1 else ''} of {self.csv_path} "
                f"{'do' if count != 1 else 'does'} not match this sweep and will run again ({shown}{more})")

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.definition.parameters) + RESULT_COLUMNS

    def missing(self) -> list[Task]:
        """The tasks without a successful row, in task order."""
        return [t for t in self.definition.tasks() if (t.args[0], t.args[1]) not in self.rows]

    def open(self) -> None:
        """Create and lock the directory, and write the files as they stand (all rows so far)."""
        self.directory.mkdir(parents=True, exist_ok=True)
        self.lock.acquire()
        self._write_csv()
        self._write_json(summary=None)
        self._csv = open(self.csv_path, "a", encoding="utf-8", newline="")

    def add(self, row: Row) -> None:
        self.rows[(row.setting_index, row.trial)] = row
        assert self._csv is not None, "ResultStore.open() first"
        self._csv.write(self._csv_line(row))
        self._csv.flush()
        now = time.monotonic()
        if now - self._last_snapshot >= max(SNAPSHOT_SECONDS, 10 * self._snapshot_cost):
            self._write_json(summary=None)

    def close(self, summary: list[dict] | None) -> None:
        """The final files: rows in task order, the summary in the JSON; then unlock."""
        if self._csv is not None:
            self._csv.close()
            self._csv = None
        try:
            self._write_csv()
            self._write_json(summary)
        finally:
            self.lock.release()

    def ordered_rows(self) -> list[Row]:
        return [self.rows[key] for key in sorted(self.rows)]

    def row_json(self, row: Row) -> dict[str, Any]:
        setting = dict(zip((p.name for p in self.definition.parameters), self.settings[row.setting_index]))
        return {"setting": setting, "trial": row.trial, "seed": row.seed, "status": row.status,
                "achieved": row.achieved, "censored": row.censored if row.ok else None, "ticks": row.ticks,
                "selections": row.selections, "stop": row.stop, "error": row.error or None}

    def _csv_line(self, row: Row) -> str:
        buffer = io.StringIO()
        cells = [format_value(v) for v in self.settings[row.setting_index]]
        cells += [row.trial, row.seed, row.status, "" if row.achieved is None else format_value(row.achieved),
                  format_value(row.censored) if row.ok else "",
                  "" if row.ticks is None else row.ticks, "" if row.selections is None else row.selections,
                  row.stop, row.error]
        csv.writer(buffer, lineterminator="\n").writerow(cells)
        return buffer.getvalue()

    def _write_csv(self) -> None:
        header = io.StringIO()
        csv.writer(header, lineterminator="\n").writerow(self.columns)
        _atomic_write(self.csv_path, header.getvalue() + "".join(self._csv_line(r) for r in self.ordered_rows()))

    def _write_json(self, summary: list[dict] | None) -> None:
        start = time.monotonic()
        rows = self.ordered_rows()
        failed = sum(not r.ok for r in rows)
        document = {
            "sweep": self.definition.as_json(),
            "tasks": self.definition.task_count,
            "finished": len(rows) - failed,
            "failed": failed,
            "censored": sum(r.censored for r in rows),
            "complete": len(rows) - failed == self.definition.task_count,
            "results": [self.row_json(r) for r in rows],
            "summary": summary,
        }
        _atomic_write(self.json_path, json.dumps(document, indent=1) + "\n")
        self._last_snapshot = time.monotonic()
        self._snapshot_cost = self._last_snapshot - start


def _count(text: str, what: str) -> int:
    """A non-negative decimal integer cell; ValueError naming ``what`` otherwise."""
    if not text.isascii() or not text.isdigit() or len(text) > 19:
        raise ValueError(f"{what} `{_clip(text)}` is not a count")
    return int(text)


def _clip(text: str) -> str:
    return text if len(text) <= 20 else text[:17] + "..."


def _atomic_write(path: Path, text: str) -> None:
    """Readers see the old file or the new one, never half of one."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
