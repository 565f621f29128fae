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

The work is split by job, one module each; this module is their public face (and the
module workers import):

* `sweep_values` — the value grammar of ``--param NAME=VALUES`` and of single overrides;
* `sweep_definition` — the definition, its settings and tasks;
* `sweep_episode` — one episode, the worker side of a task;
* `sweep_store` — the result files, the directory lock, ``--resume``'s validation;
* `sweep_loop` — the run loop (tasks out to an executor, rows into the store);
* `sweep_report` — the ranked summary, the table and the plot.
"""

from __future__ import annotations

from bndsl.runtime.sweep_definition import MAX_TASKS, METRICS, SweepDefinition, apply_setting
from bndsl.runtime.sweep_episode import run_episode, run_task
from bndsl.runtime.sweep_store import (CSV_NAME, JSON_NAME, RESULT_COLUMNS, STATUS_FAILED, STATUS_OK,
                                       DirectoryLocked, ResultStore, Row)
from bndsl.runtime.sweep_values import (MAX_VALUES, Parameter, SweepError, format_value, parse_parameter,
                                        parse_value, resolve_setting)

__all__ = [
    "CSV_NAME", "JSON_NAME", "MAX_TASKS", "MAX_VALUES", "METRICS", "RESULT_COLUMNS", "STATUS_FAILED",
    "STATUS_OK", "DirectoryLocked", "Parameter", "ResultStore", "Row", "SweepDefinition", "SweepError",
    "apply_setting", "format_value", "parse_parameter", "parse_value", "resolve_setting", "run_episode",
    "run_task",
]
