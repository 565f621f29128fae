"""Parameter sweeps: every setting of a few `params`/`plan` values, many episodes each.

A sweep is defined by a `SweepDefinition`: the checked network, the world to run it in,
and a list of `Parameter`s, each a setting name from the catalogue (`bndsl.settings`)
with the values to try.  The settings are the Cartesian product of those values, and
every (setting, trial) pair is one *task*: one episode — a closed-loop run by the project's
own run loop (`runtime.runner.run`, as `bnc run` uses it) of the network with that setting
applied (``dataclasses.replace`` on its `Params` / `Plan`) until its goals, ``--until``
or ``max_ticks``.

Trial *t* gets the world seed ``task_seed(seed, t)`` under *every* setting: all settings
meet the same start conditions (common random numbers, as `bnc experiment` gives both
arms the same start poses), so differences between settings are the settings' doing and
not the draw's.  The seed is written next to each result: ``bnc run --seed`` replays it.

Tasks run on an `runtime.execution.Executor` (local processes, a Dask cluster, or this
process); `sweep_loop.run_sweep` writes each result the moment it arrives through a `ResultStore`:

* ``results.csv`` — one row per finished task, appended and flushed as it finishes, so a
  killed sweep keeps every finished row (a torn last line is dropped on resume);
* ``results.json`` — the sweep's definition, the results so far and, at the end, the
  summary; rewritten atomically (temporary file + rename) at most every second or so.

When the sweep ends — completed or interrupted — both files are rewritten in task order
(setting, then trial), so their final content depends only on the definition, never on
the number of workers or on the order tasks finished in.  ``--resume`` checks that the
directory holds the same sweep (same program text, world, parameters, trials, seed ...),
keeps its successful rows, and runs only the tasks that are missing or failed.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import io
import itertools
import json
import math
import os
import time
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path
from typing import Any, Iterable

from bndsl import ir
from bndsl.settings import PARAMS, PLAN, SettingSpec
from bndsl.runtime.execution import Task, task_seed

MAX_VALUES = 10_000
MAX_TASKS = 10_000_000
METRICS = ("selections", "ticks", "achieved")
RESULT_COLUMNS = ("trial", "seed", "status", "achieved", "ticks", "selections", "stop", "error")
STATUS_OK = "ok"
STATUS_FAILED = "failed"
CSV_NAME = "results.csv"
JSON_NAME = "results.json"
SNAPSHOT_SECONDS = 1.0


class SweepError(ValueError):
    """A sweep that cannot be run as asked (bad parameter, mismatched resume); one line."""


# --- parameters ----------------------------------------------------------------------------


@dataclass(frozen=True)
class Parameter:
    """One swept setting: its catalogue entry, the block it lives in, and its values.

    Values are kept as the user would write them — float for numbers, int for integers,
    bool, or a word (``score`` takes ``paper`` or ``default``) — and turned into the IR's
    value only by `apply_setting`.
    """

    name: str
    section: str                       # "params" or "plan"
    spec: SettingSpec
    values: tuple


def resolve_setting(name: str) -> tuple[str, SettingSpec]:
    """(block, catalogue entry) of ``name``: ``phi``, ``params.phi``, ``depth``, ``plan.depth``."""
    section, dot, bare = name.rpartition(".")
    catalogues = {"params": PARAMS, "plan": PLAN}
    if dot and section not in catalogues:
        raise SweepError(f"no setting block `{section}` (settings live in `params` or `plan`)")
    for block, catalogue in catalogues.items():
        if (not dot or section == block) and bare in catalogue:
            return block, catalogue[bare]
    known = f"params: {', '.join(PARAMS)}; plan: {', '.join(n for n in PLAN)}"
    raise SweepError(f"unknown parameter `{name}` ({known})")


def parse_parameter(text: str) -> Parameter:
    """``NAME=VALUES`` (``gamma=20,40,80`` or ``gamma=10:50:10``) as a `Parameter`.

    A range ``START:STOP[:STEP]`` includes STOP when the steps land on it (``10:50:10`` is
    10, 20, 30, 40, 50; STEP defaults to 1 and may be negative); it is computed in decimal
    so ``0.1:0.3:0.1`` gives 0.1, 0.2, 0.3 and not 0.30000000000000004.  Every value must be
    one the setting accepts (`SettingSpec.accepts`), and no value may appear twice.
    """
    name, sep, values_text = text.partition("=")
    name, values_text = name.strip(), values_text.strip()
    if not sep or not name:
        raise SweepError(f"--param expects NAME=VALUES, got `{text}`")
    section, spec = resolve_setting(name)
    if not values_text:
        raise SweepError(f"--param {spec.name}: no values")
    if ":" in values_text:
        values = _parse_range(spec, values_text)
    else:
        values = [_parse_value(spec, item.strip()) for item in values_text.split(",")]
    seen: set = set()
    for value in values:
        if value in seen:
            raise SweepError(f"--param {spec.name}: the value {format_value(value)} is listed twice")
        seen.add(value)
    return Parameter(spec.name, section, spec, tuple(values))


def _parse_range(spec: SettingSpec, text: str) -> list:
    if spec.kind not in ("number", "integer"):
        raise SweepError(f"--param {spec.name}: a range needs a numeric setting, and {spec.name} is "
                         f"{spec.range_text()}")
    parts = text.split(":")
    if len(parts) not in (2, 3):
        raise SweepError(f"--param {spec.name}: a range is START:STOP or START:STOP:STEP, got `{text}`")
    try:
        start, stop, step = (Decimal(p.strip()) for p in (parts + ["1"])[:3])
    except InvalidOperation:
        raise SweepError(f"--param {spec.name}: `{text}` is not a range of numbers") from None
    if not all(d.is_finite() for d in (start, stop, step)):
        raise SweepError(f"--param {spec.name}: `{text}` is not a range of finite numbers")
    if step == 0:
        raise SweepError(f"--param {spec.name}: the range `{text}` has step 0")
    count = int((stop - start) / step) + 1 if (stop - start) / step >= 0 else 0
    if count == 0:
        raise SweepError(f"--param {spec.name}: the range `{text}` is empty")
    if count > MAX_VALUES:
        raise SweepError(f"--param {spec.name}: the range `{text}` has {count} values (at most {MAX_VALUES})")
    return [_checked(spec, start + i * step, text) for i in range(count)]


def _parse_value(spec: SettingSpec, text: str) -> Any:
    if not text:
        raise SweepError(f"--param {spec.name}: an empty value in the list")
    if spec.kind in ("word", "score"):
        if text not in spec.words:
            raise SweepError(f"--param {spec.name}: `{text}` is not {spec.range_text()}")
        return text
    if spec.kind == "bool":
        if text not in ("true", "false"):
            raise SweepError(f"--param {spec.name}: `{text}` is not {spec.range_text()}")
        return text == "true"
    try:
        number = Decimal(text)
    except InvalidOperation:
        raise SweepError(f"--param {spec.name}: `{text}` is not a number") from None
    return _checked(spec, number, text)


def _checked(spec: SettingSpec, number: Decimal, text: str) -> float | int:
    if not number.is_finite():
        raise SweepError(f"--param {spec.name}: `{text}` is not a finite number")
    value = float(number)
    if spec.kind == "integer" and number == number.to_integral_value():
        value = int(number)
    if not spec.accepts(value):
        raise SweepError(f"--param {spec.name}={format_value(value)}: out of range, {spec.name} must be "
                         f"{spec.range_text()}")
    return value


def format_value(value: Any) -> str:
    """A value as the CSV, the table and the plot show it (``true``, ``20.0``, ``8``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def apply_setting(network: ir.Network, parameters: Iterable[Parameter], values: Iterable[Any]) -> ir.Network:
    """``network`` with each parameter set to its value (the plan block is created with
    its defaults when the program has none and a plan setting is swept)."""
    changes: dict[str, dict[str, Any]] = {"params": {}, "plan": {}}
    for parameter, value in zip(parameters, values):
        if parameter.spec.kind == "score":
            value = None if value == "default" else value
        elif parameter.spec.kind == "number":
            value = float(value)
        changes[parameter.section][parameter.name] = value
    replaced = {}
    if changes["params"]:
        replaced["params"] = dataclasses.replace(network.params, **changes["params"])
    if changes["plan"]:
        replaced["plan"] = dataclasses.replace(network.plan or ir.Plan(), **changes["plan"])
    return dataclasses.replace(network, **replaced) if replaced else network


# --- the definition, shared with every worker ----------------------------------------------


@dataclass(frozen=True)
class SweepDefinition:
    """Everything a task needs besides its own (setting, trial, seed); sent to workers."""

    program: str                       # the file as given on the command line
    program_sha256: str
    network: ir.Network
    world: str
    parameters: tuple[Parameter, ...]
    trials: int
    seed: int
    planning: bool = False
    max_ticks: int = 1000
    until: str | None = None
    world_options: tuple[tuple[str, str], ...] = ()
    metric: str = "selections"

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        for name in names:
            if names.count(name) > 1:
                raise SweepError(f"--param {name} is given twice")
        if self.trials < 1:
            raise SweepError(f"--trials must be at least 1, got {self.trials}")
        if self.seed < 0:
            raise SweepError(f"--seed must be 0 or more, got {self.seed}")
        if self.metric not in METRICS:
            raise SweepError(f"--metric must be one of {', '.join(METRICS)}")
        plan_settings = [p.name for p in self.parameters if p.section == "plan"]
        if plan_settings and not self.planning:
            raise SweepError(f"--param {plan_settings[0]} is a plan setting, but planning is off (add --plan)")
        if self.until is not None and self.until not in [b.name for b in self.network.behaviors]:
            raise SweepError(f"--until: no behavior `{self.until}` in `{self.network.name}`")
        if self.task_count > MAX_TASKS:
            raise SweepError(f"the sweep has {self.task_count} tasks (at most {MAX_TASKS})")

    @property
    def settings(self) -> list[tuple]:
        """Every combination of the parameters' values, the first parameter varying slowest."""
        return list(itertools.product(*(p.values for p in self.parameters)))

    def setting(self, index: int) -> tuple:
        """``settings[index]`` without building the list (a worker needs one setting)."""
        values = []
        for parameter in reversed(self.parameters):
            index, position = divmod(index, len(parameter.values))
            values.append(parameter.values[position])
        return tuple(reversed(values))

    @property
    def task_count(self) -> int:
        return math.prod(len(p.values) for p in self.parameters) * self.trials

    def trial_seed(self, trial: int) -> int:
        return task_seed(self.seed, trial)

    def as_json(self) -> dict[str, Any]:
        """The definition as stored in ``results.json`` and compared on ``--resume``."""
        return {
            "program": self.program,
            "program_sha256": self.program_sha256,
            "network": self.network.name,
            "world": self.world,
            "world_options": dict(self.world_options),
            "plan": self.planning,
            "max_ticks": self.max_ticks,
            "until": self.until,
            "trials": self.trials,
            "seed": self.seed,
            "metric": self.metric,
            "parameters": {p.name: list(p.values) for p in self.parameters},
        }

    @property
    def digest(self) -> str:
        text = json.dumps(self.as_json(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def tasks(self) -> list[Task]:
        """One task per (setting, trial), in task order."""
        digest = self.digest
        seeds = [self.trial_seed(trial) for trial in range(self.trials)]
        return [
            Task(f"bn-sweep-{digest}-{index}-{trial}", (index, trial, seeds[trial]))
            for index in range(self.task_count // self.trials)
            for trial in range(self.trials)
        ]


def run_episode(network: ir.Network, world_name: str, seed: int, *, plan: bool = False, max_ticks: int = 1000,
                until: str | None = None, world_options: dict[str, str] | None = None) -> dict[str, Any]:
    """One closed-loop run of ``network`` in a fresh ``world_name`` world seeded ``seed``.

    Returns the run record's JSON (`RunRecord.as_json`, what `bnc run --json` reports).
    With ``plan`` the network's plan block (its defaults if it has none) drives the
    planner.  This is the unit `bnc sweep` and `bnc experiment` run as tasks; the loop
    itself is `runtime.runner.run`, the one `bnc run` uses.
    """
    from bndsl.runtime.runner import run
    from bndsl.runtime.worlds import create_world

    world = create_world(world_name, network, world_options or {})
    until_index = None if until is None else network.behavior_index(until)
    record = run(network, world, plan=network.plan or ir.Plan(), planning=plan, seed=seed,
                 max_ticks=max_ticks, until=until_index)
    return record.as_json()


def run_task(definition: SweepDefinition, setting_index: int, trial: int, seed: int) -> dict[str, Any]:
    """The worker side of one task: the episode's measures (no setting, no timing, so the
    result depends on the arguments alone)."""
    network = apply_setting(definition.network, definition.parameters, definition.setting(setting_index))
    summary = run_episode(network, definition.world, seed, plan=definition.planning,
                          max_ticks=definition.max_ticks, until=definition.until,
                          world_options=dict(definition.world_options))
    return {key: summary[key] for key in ("achieved", "ticks", "selections", "stop")}


# --- results on disk -----------------------------------------------------------------------


@dataclass
class Row:
    """One finished task, as written to the CSV and the JSON."""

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


class ResultStore:
    """``DIR/results.csv`` and ``DIR/results.json`` of one sweep (see the module docstring).

    `prepare` only reads and validates (nothing is written, so bad input leaves no trace);
    `open` creates the directory and the files; `add` records a row; `close` writes the
    final, task-ordered files.
    """

    def __init__(self, directory: Path, definition: SweepDefinition, rows: dict[tuple[int, int], Row]):
        self.directory = directory
        self.definition = definition
        self.settings = definition.settings
        self.rows = rows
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
        if directory.exists() and not directory.is_dir():
            raise SweepError(f"--out {directory}: exists and is not a directory")
        csv_path, json_path = directory / CSV_NAME, directory / JSON_NAME
        has_results = csv_path.exists() or json_path.exists()
        store = cls(directory, definition, {})
        if not has_results:
            return store
        if not resume:
            raise SweepError(f"--out {directory}: already holds a sweep "
                             f"(add --resume to finish it, or choose another directory)")
        store.rows = store._read_previous()
        return store

    def _read_previous(self) -> dict[tuple[int, int], Row]:
        try:
            stored = json.loads(self.json_path.read_text(encoding="utf-8"))["sweep"]
        except (OSError, ValueError, KeyError, TypeError):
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
        text = self.csv_path.read_text(encoding="utf-8")
        if text and not text.endswith("\n"):
            text = text[: text.rfind("\n") + 1]        # the torn last line of a killed sweep
        reader = csv.reader(io.StringIO(text))
        header = next(reader, None)
        if header is not None and tuple(header) != self.columns:
            raise SweepError(f"--resume: {self.csv_path} has other columns than this sweep's")
        index_of = {tuple(format_value(v) for v in s): i for i, s in enumerate(self.settings)}
        count = len(self.definition.parameters)
        rows: dict[tuple[int, int], Row] = {}
        for cells in reader:
            if len(cells) != len(self.columns):
                continue
            index = index_of.get(tuple(cells[:count]))
            record = dict(zip(RESULT_COLUMNS, cells[count:]))
            if index is None or record["status"] != STATUS_OK:
                continue                                # failed tasks run again
            trial = int(record["trial"])
            rows[(index, trial)] = Row(index, trial, int(record["seed"]), STATUS_OK, record["achieved"] == "true",
                                       int(record["ticks"]), int(record["selections"]), record["stop"])
        return rows

    @property
    def columns(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.definition.parameters) + RESULT_COLUMNS

    def missing(self) -> list[Task]:
        """The tasks without a successful row, in task order."""
        return [t for t in self.definition.tasks() if (t.args[0], t.args[1]) not in self.rows]

    def open(self) -> None:
        """Create the directory and write the files as they stand (all rows so far)."""
        self.directory.mkdir(parents=True, exist_ok=True)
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
        """The final files: rows in task order, the summary in the JSON."""
        if self._csv is not None:
            self._csv.close()
            self._csv = None
        self._write_csv()
        self._write_json(summary)

    def ordered_rows(self) -> list[Row]:
        return [self.rows[key] for key in sorted(self.rows)]

    def row_json(self, row: Row) -> dict[str, Any]:
        setting = dict(zip((p.name for p in self.definition.parameters), self.settings[row.setting_index]))
        return {"setting": setting, "trial": row.trial, "seed": row.seed, "status": row.status,
                "achieved": row.achieved, "ticks": row.ticks, "selections": row.selections,
                "stop": row.stop, "error": row.error or None}

    def _csv_line(self, row: Row) -> str:
        buffer = io.StringIO()
        cells = [format_value(v) for v in self.settings[row.setting_index]]
        cells += [row.trial, row.seed, row.status, "" if row.achieved is None else format_value(row.achieved),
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
            "complete": len(rows) - failed == self.definition.task_count,
            "results": [self.row_json(r) for r in rows],
            "summary": summary,
        }
        _atomic_write(self.json_path, json.dumps(document, indent=1) + "\n")
        self._last_snapshot = time.monotonic()
        self._snapshot_cost = self._last_snapshot - start


def _atomic_write(path: Path, text: str) -> None:
    """Readers see the old file or the new one, never half of one."""
    temporary = path.with_name(f".{path.name}.tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)


def _short(value: Any) -> str:
    text = json.dumps(value)
    return text if len(text) <= 60 else text[:57] + "..."
