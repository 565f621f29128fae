"""The sweep's run loop: missing tasks out to an executor, each result into the store.

Apart from the store (`sweep_store`) because the loop closes the store with the summary of
`sweep_report`, which itself reads the store's rows.
"""

from __future__ import annotations

from typing import Callable, Iterator

from bndsl.runtime.execution import Executor, Outcome
from bndsl.runtime.sweep_episode import run_task
from bndsl.runtime.sweep_store import STATUS_FAILED, STATUS_OK, ResultStore, Row
from bndsl.runtime.sweep_report import summarize


def run_sweep(store: ResultStore, executor: Executor,
              on_row: Callable[[Row], None] | None = None) -> list[Row]:
    """Run the store's missing tasks on ``executor``, recording each as it finishes.

    ``on_row`` sees every new row (progress bars, failure messages; a test may raise
    KeyboardInterrupt from it).  However the loop ends, the files are closed in their
    final order, with the summary (`sweep_report.summarize`) of what finished.
    Returns the rows of this run's tasks, in the order they finished.
    """
    tasks = store.missing()
    new_rows: list[Row] = []
    store.open()
    try:
        outcomes: Iterator[Outcome] = executor.run(run_task, store.definition, tasks)
        try:
            for outcome in outcomes:
                row = _row(outcome)
                store.add(row)
                new_rows.append(row)
                if on_row is not None:
                    on_row(row)
        finally:
            close = getattr(outcomes, "close", None)
            if close is not None:
                close()
    finally:
        store.close(summary=summarize(store))
    return new_rows


def _row(outcome: Outcome) -> Row:
    index, trial, seed = outcome.task.args
    if not outcome.ok:
        return Row(index, trial, seed, STATUS_FAILED, error=outcome.error or "")
    value = outcome.value
    return Row(index, trial, seed, STATUS_OK, bool(value["achieved"]), int(value["ticks"]),
               int(value["selections"]), str(value["stop"]))
