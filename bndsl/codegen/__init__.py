"""The C99 code generator: a checked `ir.Network` → ``NAME.h``, ``NAME.c`` (and the driver).

`model.build_context` makes every decision (identifiers, C expressions, tables, layouts);
the jinja2 templates in ``templates/`` only loop over that typed context and print.  The
driver's fixed part (its JSON Lines reader and number printer) is hand-written C in
``support/``, copied beside the generated files so the output stays standalone.  The
generated code is C99 with no heap, no globals that would stop two networks sharing a
program, and every size fixed at compile time (spec/c_backend.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jinja2

from bndsl import ir
from bndsl.codegen import cortex_m
from bndsl.codegen.model import Context, build_context

TEMPLATES = Path(__file__).with_name("templates")
SUPPORT = Path(__file__).with_name("support")

DRIVER_SUPPORT = ("bn_json_lines.h", "bn_json_lines.c", "bn_repr.h", "bn_repr.c")
"""The fixed files of the `bnc step` driver, copied from ``support/`` beside its ``main.c``."""


def _comment(text: object) -> str:
    """Text that is safe inside a C block comment: printable ASCII only, no ``*/``."""
    raw = "".join(ch if 32 <= ord(ch) < 127 else "?" for ch in str(text))
    return raw.replace("*/", "* /").replace("/*", "/ *")


def _wrap(values: tuple[str, ...], per_line: int = 16, indent: str = "    ") -> str:
    """Initializer values, ``per_line`` to a line (a zero-length table gets one 0)."""
    items = list(values) or ["0"]
    lines = [", ".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    return ",\n".join(indent + line for line in lines)


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
        autoescape=False,
    )
    env.filters["comment"] = _comment
    env.filters["wrap"] = _wrap
    env.filters["at_least_one"] = lambda n: max(int(n), 1)
    return env


@dataclass(frozen=True)
class Generated:
    """The generated files: ``{file name: text}`` and the context they came from."""

    files: dict[str, str]
    context: Context

    @property
    def driver_files(self) -> tuple[str, ...]:
        """The files of the `bnc step` driver (``main.c`` and its fixed support), present
        with ``main=True``: an executable needs them, the network's library does not."""
        return tuple(name for name in ("main.c", *DRIVER_SUPPORT) if name in self.files)

    def write(self, directory: str | Path) -> list[Path]:
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written = []
        for name, text in self.files.items():
            path = out / name
            path.write_text(text, encoding="ascii")
            written.append(path)
        return written


def _int_needed(ctx: Context) -> int:
    sizes = [32767, ctx.n_behaviors, ctx.n_sensors, ctx.n_goals, int(ctx.network.params.max_rounds)]
    sizes += [t.length for t in ctx.tables]
    return max(sizes)


def generate(network: ir.Network, *, main: bool = False, plan: bool = True, rule: str | None = None,
             harness: cortex_m.InputTable | None = None, engine: str | None = None,
             real: str | None = None) -> Generated:
    """C sources for ``network``; ``main`` adds the `bnc step`-compatible driver,
    ``plan=False`` leaves the behavior search tree out even when the program has a plan,
    ``rule`` overrides the program's spreading dialect, ``harness`` adds the bare-metal
    Cortex-M harness over that input table with its start-up and linker script, ``engine``
    forces the threshold loop (``general`` or ``unrolled``; None: by the network's size),
    ``real`` the precision of `real` values (``double``, None, or ``float``: `bndsl.reals`)."""
    ctx = build_context(network, plan=plan, rule=rule, engine=engine, real=real)
    env = _environment()
    # ``real``: the C type of `real` values; ``lit``: the suffix a literal of that type takes
    values = {"ctx": ctx, "P": ctx.prefix, "PU": ctx.PREFIX, "guard": f"{ctx.PREFIX}_H",
              "int_needed": _int_needed(ctx), "real": ctx.real_ctype, "lit": ctx.real_suffix}
    files = {
        f"{ctx.prefix}.h": env.get_template("network.h.j2").render(values),
        f"{ctx.prefix}.c": env.get_template("network.c.j2").render(values),
    }
    if main:
        files["main.c"] = env.get_template("main.c.j2").render(values)
        for name in DRIVER_SUPPORT:
            files[name] = (SUPPORT / name).read_text(encoding="ascii")
    if harness is not None:
        for name, template in cortex_m.FILES.items():
            files[name] = env.get_template(template).render(values, harness=harness)
    return Generated(files, ctx)
