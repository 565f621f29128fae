"""`bnc compile --report`: the memory a generated network needs, exactly.

RAM is the caller-owned structs (`NAME_state`, `NAME_inputs`, `NAME_outputs`, and with a
plan `NAME_planner`); ROM is the constant tables.  Sizes are computed with ctypes from the
same `Field` lists the templates print, i.e. with this machine's C ABI (padding included);
`tests/test_codegen.py` checks them against ``sizeof`` in the compiled code.
"""

from __future__ import annotations

from bndsl.codegen.layout import Field, struct_size, struct_type
from bndsl.codegen.model import Context

UNUSED = Field("int", "unused")


def sizes(ctx: Context) -> dict[str, int]:
    """Bytes of every struct and table: ``{"state": …, "table:NAME": …}``."""
    result = {
        "state": struct_size(ctx.state_fields),
        "inputs": struct_size(ctx.input_fields or [UNUSED]),
        "outputs": struct_size(ctx.output_fields or [UNUSED]),
    }
    if ctx.plan is not None:
        nested = {f"{ctx.prefix}_state": struct_type("state", ctx.state_fields),
                  f"{ctx.prefix}_inputs": struct_type("inputs", ctx.input_fields or [UNUSED])}
        result["planner"] = struct_size(ctx.plan.fields(), nested)
    for table in ctx.all_tables:
        result[f"table:{table.name}"] = table.size
    return result


def render(ctx: Context) -> str:
    """The report as a small table for people."""
    found = sizes(ctx)
    ram = [(f"{ctx.prefix}_{k}", v) for k, v in found.items() if not k.startswith("table:")]
    rom = [(k[len("table:"):], v) for k, v in found.items() if k.startswith("table:")]
    width = max(len(k) for k, _ in ram + rom) + 4

    def row(name: str, value: int) -> str:
        return f"  {name}".ljust(width) + f"{value:>10}"

    lines = [f"network `{ctx.network.name}` ({ctx.rule} rules): {ctx.n_behaviors} behaviors, "
             f"{ctx.n_sensors} sensors, {ctx.n_goals} goals, {ctx.n_enable} enabling and "
             f"{ctx.n_conflict} conflicting pairs",
             "RAM, caller-owned structs (bytes):"]
    lines += [row(k, v) for k, v in ram]
    lines += [row("total", sum(v for _, v in ram)), "ROM, constant tables (bytes):"]
    lines += [row(k, v) for k, v in rom]
    lines.append(row("total", sum(v for _, v in rom)))
    return "\n".join(lines)
