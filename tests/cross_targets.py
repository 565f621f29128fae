"""Cross toolchains for the tests: the generated C built for other instruction sets and run.

A `Target` is a C compiler with its flags and, for another instruction set, the QEMU
user-mode emulator that runs its static executables on this machine.  `build_corpus`
compiles many networks' `--main` drivers into one executable (each driver's ``main``
renamed, a dispatcher calling them in turn over the input files named on its command
line), so a target costs one compiler run and one emulator start, not one per case.

Which targets can run here depends on what is installed (.ci/run installs all of them);
`missing` says what a target lacks, and tests/conftest.py sums the skipped ones up in
one line.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

from bndsl import codegen, ir
from bndsl.codegen import cortex_m
from bndsl.runtime import c_backend
from bndsl.runtime.bare_metal import input_rows, trace_records
from bndsl.runtime.trace import format_record

STRICT = ("-Wall", "-Wextra", "-Werror", "-pedantic")


# GNU C at -O3: the mode in which GCC contracts a * b + c into fused multiply-adds unless
# the source says otherwise; with -Werror, the generated code is warning-free there too.
OPTIMIZED = ("-std=gnu11", "-O3")


@dataclass(frozen=True)
class Target:
    """A compiler, its language mode and optimization (``mode``), the flags that choose the
    machine, and the command that runs what it builds (empty: run directly)."""

    name: str
    description: str
    cc: str
    machine: tuple[str, ...] = ()
    runner: tuple[str, ...] = ()
    mode: tuple[str, ...] = OPTIMIZED
    bare_metal = False

    def missing(self) -> list[str]:
        """The tools of this target that are not on the PATH."""
        return [tool for tool in (self.cc, *self.runner[:1]) if shutil.which(tool) is None]

    def command(self, extra: Sequence[str] = ()) -> list[str]:
        return [*self.mode, *self.machine, *STRICT, *extra]

    def compile(self, sources: Sequence[str], cwd: Path, output: str | None = None,
                extra: Sequence[str] = ()) -> None:
        """Compile ``sources`` in ``cwd``: linked into ``output``, or to objects when None."""
        self.objects([(sources, extra)], cwd, output)

    def objects(self, batches: Sequence[tuple[Sequence[str], Sequence[str]]], cwd: Path,
                output: str | None = None) -> None:
        """Compile each batch (sources, extra flags) in its own compiler process, all at
        once (the machine has two cores); to objects, or linked into ``output``."""
        tail = ["-c"] if output is None else ["-lm", "-o", output]
        commands = [[self.cc, *self.command(extra), *sources, *tail] for sources, extra in batches]
        running = [subprocess.Popen(c, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                   for c in commands]
        for command, process in zip(commands, running):
            _, errors = process.communicate()
            if process.returncode != 0:
                raise AssertionError(f"{' '.join(command)} failed:\n{errors[-4000:]}")

    def run(self, executable: Path, arguments: Sequence[str], timeout: float = 120) -> str:
        result = subprocess.run([*self.runner, str(executable), *arguments], capture_output=True,
                                text=True, timeout=timeout)
        if result.returncode != 0:
            raise AssertionError(f"{self.name}: {executable.name} exited {result.returncode}: "
                                 f"{result.stderr[-2000:]}")
        return result.stdout


@dataclass(frozen=True)
class BoardTarget(Target):
    """A bare-metal target run on a board QEMU emulates; the program's semihosting output
    goes to a file, so that QEMU's own messages cannot mix with it."""

    board: str = ""
    bare_metal = True
    LINK = ("-nostartfiles", "-T", "cortex_m.ld")

    def compile(self, sources: Sequence[str], cwd: Path, output: str | None = None,
                extra: Sequence[str] = ()) -> None:
        super().compile(sources, cwd, output, extra if output is None else (*extra, *self.LINK))

    def run(self, executable: Path, arguments: Sequence[str] = (), timeout: float = 120) -> str:
        with tempfile.TemporaryDirectory(prefix="cross-semihosting-") as scratch:
            out = Path(scratch) / "out.txt"
            command = [*self.runner, "-M", self.board, "-display", "none", "-monitor", "none", "-serial", "null",
                       "-chardev", f"file,id=out,path={out}", "-semihosting-config",
                       "enable=on,target=native,chardev=out", "-kernel", str(executable)]
            result = subprocess.run(command, capture_output=True, text=True, timeout=timeout)
            text = out.read_text() if out.exists() else ""
        if result.returncode != 0:
            raise AssertionError(f"{self.name}: {executable.name} exited {result.returncode}: "
                                 f"{result.stderr[-2000:]} {text[-2000:]}")
        return text


# aarch64 and s390x always have fused multiply-add; 32-bit ARM is the Khepera IV's
# Cortex-A8 (VFPv3 and NEON, no fused multiply-add).  -static: qemu-user then needs no
# target libraries.
LINUX_TARGETS = (
    Target("armhf", "32-bit ARM, hard float (Cortex-A8)", "arm-linux-gnueabihf-gcc",
           ("-static", "-mcpu=cortex-a8", "-mfpu=neon"), ("qemu-arm",)),
    Target("aarch64", "64-bit ARM", "aarch64-linux-gnu-gcc", ("-static",), ("qemu-aarch64",)),
    Target("s390x", "IBM Z, big-endian", "s390x-linux-gnu-gcc", ("-static",), ("qemu-s390x",)),
)
HOST_TARGETS = (
    Target("gcc-native", "this machine, gcc -march=native", "gcc", ("-march=native",)),
    Target("clang-native", "this machine, clang -march=native", "clang", ("-march=native",)),
)
# Bare metal: Cortex-M4 with its single-precision FPU (doubles in software either way) and
# Cortex-M3 without one, as QEMU's MPS2 boards AN386 and AN385 emulate them.
BARE_METAL_TARGETS = (
    BoardTarget("cortex-m4", "Cortex-M4F, bare metal (mps2-an386)", "arm-none-eabi-gcc",
                ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"), ("qemu-system-arm",),
                board="mps2-an386"),
    BoardTarget("cortex-m3", "Cortex-M3, bare metal (mps2-an385)", "arm-none-eabi-gcc",
                ("-mcpu=cortex-m3", "-mthumb"), ("qemu-system-arm",), board="mps2-an385"),
)


@dataclass(frozen=True)
class Case:
    """One network in one dialect and precision over one input file; ``prefix`` is its C name."""

    name: str
    network: ir.Network
    rule: str
    inputs: Path
    real: str = "double"

    @property
    def prefix(self) -> str:
        return f"{self.name}_{self.rule}" + ("" if self.real == "double" else f"_{self.real}")


def _dispatcher(prefixes: Sequence[str]) -> str:
    """A ``main`` that runs driver k over the k-th file of its command line, a line holding
    ``#`` after each, so one process prints every case's trace."""
    lines = ["#include <stdio.h>", ""]
    lines += [f"int {p}_driver(int argc, char **argv);" for p in prefixes]
    lines += ["", "static int (*const drivers[])(int, char **) = {"]
    lines += [f"    {p}_driver," for p in prefixes]
    lines += [
        "};", "",
        "int main(int argc, char **argv)",
        "{",
        "    int k, status = 0;",
        f"    for (k = 0; k + 1 < argc && k < {len(prefixes)}; ++k) {{",
        "        char *args[3];",
        "        args[0] = argv[0];",
        "        args[1] = argv[k + 1];",
        "        args[2] = 0;",
        "        status |= drivers[k](2, args);",
        "        puts(\"#\");",
        "    }",
        "    return status;",
        "}", "",
    ]
    return "\n".join(lines)


def _board_dispatcher(prefixes: Sequence[str]) -> str:
    """The bare-metal ``main``: every case's harness in turn (their input tables are
    compiled in), a line holding ``#`` after each."""
    lines = ["void cortex_m_write(const char *text);", ""]
    lines += [f"int {p}_harness(void);" for p in prefixes]
    lines += ["", "int main(void)", "{", "    int status = 0;"]
    for p in prefixes:
        lines += [f"    status |= {p}_harness();", '    cortex_m_write("#\\n");']
    lines += ["    return status;", "}", ""]
    return "\n".join(lines)


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def corpus_sources(cases: Sequence[Case], transform=lambda name, text: text, bare_metal: bool = False) -> dict[str, str]:
    """The files of one executable running every case's driver, or with ``bare_metal``
    its Cortex-M harness (``transform`` may edit a generated file's text, e.g. to show
    what a missing guarantee changes)."""
    files: dict[str, str] = {}
    for case in cases:
        network = replace(case.network, name=case.prefix)     # a C prefix of its own
        harness = None
        if bare_metal:
            harness = cortex_m.input_table(network, input_rows(network, _records(case.inputs)))
        generated = codegen.generate(network, main=not bare_metal, plan=False, rule=case.rule, harness=harness,
                                     real=case.real)
        for name, text in generated.files.items():
            if name in ("main.c", "harness.c"):
                role = "driver" if name == "main.c" else "harness"
                name, text = f"{case.prefix}_{name}", f"#define main {case.prefix}_{role}\n" + text
            files.setdefault(name, transform(name, text))
    files["dispatch.c"] = (_board_dispatcher if bare_metal else _dispatcher)([c.prefix for c in cases])
    return files


SUPPORT = ("_main.c", "_harness.c", "dispatch.c", "cortex_m_startup.c",
           *(name for name in codegen.DRIVER_SUPPORT if name.endswith(".c")))


def build_corpus(target: Target, files: dict[str, str]) -> Path:
    """The executable of ``target`` built from `corpus_sources` ``files``, once per content:
    cached like `bnc step --backend c`'s builds (``$BNDSL_CACHE``).  The networks are
    compiled with the target's own flags; the drivers, harnesses and start-up (`SUPPORT`)
    at -O0, in a second compiler process beside them: input reading, printing and
    dispatch, integer code and library calls whose output no optimization changes, which
    at -O3 took 40 % of a target's build."""
    digest = hashlib.sha256(" ".join([target.cc, *target.command()]).encode())
    for name in sorted(files):
        digest.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    directory = c_backend.cache_dir() / f"cross-{target.name}-{digest.hexdigest()[:24]}"
    executable = directory / "corpus"
    if executable.exists():
        return executable
    directory.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f"cross-{target.name}-", dir=directory.parent))
    for name, text in files.items():
        (work / name).write_text(text, encoding="ascii")
    drivers = sorted(n for n in files if n.endswith(SUPPORT))
    networks = sorted(n for n in files if n.endswith(".c") and n not in drivers)
    target.objects([(drivers, ("-O0",)), (networks, ())], work)
    target.compile([n[:-2] + ".o" for n in (*drivers, *networks)], work, "corpus")
    try:
        work.rename(directory)
    except OSError:                 # built meanwhile by another process
        shutil.rmtree(work, ignore_errors=True)
    return executable


def run_corpus(target: Target, executable: Path, cases: Sequence[Case]) -> dict[str, list[str]]:
    """Each case's trace lines as the target's executable prints them, by prefix: the
    JSON lines of `bnc step` (a bare-metal harness's bit patterns read back into them)."""
    out = target.run(executable, [] if target.bare_metal else [str(c.inputs) for c in cases])
    chunks = out.split("#\n")
    assert len(chunks) == len(cases) + 1 and chunks[-1] == "", f"{target.name}: output not in {len(cases)} parts"
    traces = {}
    for case, chunk in zip(cases, chunks):
        lines = chunk.splitlines()
        if target.bare_metal:
            lines = [format_record(r) for r in trace_records(case.network, lines)]
        traces[case.prefix] = lines
    return traces


def targets() -> tuple[Target, ...]:
    """Every target the cross tests build for."""
    return LINUX_TARGETS + HOST_TARGETS + BARE_METAL_TARGETS


def summary() -> str:
    """One line: the targets that ran, and those skipped with what they lack."""
    ran = [t.name for t in targets() if not t.missing()]
    skipped = [f"{t.name} (no {', '.join(t.missing())})" for t in targets() if t.missing()]
    if not skipped:
        return f"cross targets: all {len(ran)} ran ({', '.join(ran)})"
    return (f"cross targets skipped: {'; '.join(skipped)} -- ran: {', '.join(ran) or 'none'}"
            " (.ci/run installs them with apt-get)")
