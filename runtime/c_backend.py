"""The C backend at run time: compile generated C with the system compiler, run or load it.

Two ways in, both over the sources `bndsl.codegen` writes:

- `run_trace` (the ``"c"`` entry of `runtime.backends`, behind `bnc step --backend c` and
  the conformance runner): builds the `--main` driver as an executable, feeds it the input
  records as JSON Lines and parses the trace lines it prints.
- `CBackend`: the network compiled to a shared library and loaded with ctypes, the ``c``
  tick backend (`runtime.tick_backend`) of the one interpreter, so `bnc run --backend c`
  and the planner, its forward model's `do` blocks included, drive compiled code.

Builds are cached by the SHA-256 of the sources and the compiler command, in
``$BNDSL_CACHE`` (default ``~/.cache/bndsl/c``), so a network is compiled once per machine
and a test session pays the compiler only for networks it has not seen.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import json
import math
import os
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path
from typing import Any, Iterable, Iterator, Mapping, Sequence

import numpy as np

from bndsl import codegen, ir
from bndsl.runtime.tick import Spread, State

CC_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


class CompileError(RuntimeError):
    """The C compiler rejected generated code (a bug in the generator: it never should)."""


def compiler() -> str | None:
    """The C compiler: ``$CC``, else the first of cc, gcc, clang on the PATH."""
    wanted = os.environ.get("CC")
    if wanted:
        return shutil.which(wanted)
    for name in ("cc", "gcc", "clang"):
        found = shutil.which(name)
        if found:
            return found
    return None


def available() -> bool:
    return compiler() is not None


def unavailable_reason() -> str:
    return "no C compiler found (set CC or install cc)"


def cache_dir() -> Path:
    """``$BNDSL_CACHE``, else ``~/.cache/bndsl/c``, else (no writable home) a temp directory."""
    root = os.environ.get("BNDSL_CACHE")
    if root:
        return Path(root)
    home = Path.home() / ".cache" / "bndsl" / "c"
    try:
        home.mkdir(parents=True, exist_ok=True)
        return home
    except OSError:
        return Path(tempfile.gettempdir()) / f"bndsl-c-{os.getuid() if hasattr(os, 'getuid') else 0}"


def build(generated: codegen.Generated, kind: str = "exe", extra_flags: Sequence[str] = (),
          cache: Path | None = None, extra_files: Mapping[str, str] | None = None) -> Path:
    """Compile ``generated`` (plus ``extra_files``, e.g. a benchmark's own driver) to an
    executable (``kind="exe"``: the files must hold one ``main``) or a shared library
    (``kind="shared"``, the driver's files left out) and return its path; cached by content."""
    cc = compiler()
    if cc is None:
        raise CompileError(unavailable_reason())
    prefix = generated.context.prefix
    files = {**generated.files, **(extra_files or {})}
    driver = () if kind == "exe" else generated.driver_files
    sources = sorted(name for name in files if name.endswith(".c") and name not in driver)
    flags = list(CC_FLAGS) + list(extra_flags)
    if kind == "shared":
        flags += ["-shared", "-fPIC"]
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    digest.update(" ".join([cc, kind, *flags]).encode())
    key = digest.hexdigest()[:24]
    root = (cache or cache_dir()) / f"{prefix}-{key}"
    target = root / (prefix + (".so" if kind == "shared" else ""))
    if target.exists():
        return target
    root.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f"{prefix}-", dir=root.parent))
    try:
        for name, text in files.items():
            (work / name).write_text(text, encoding="ascii")
        command = [cc, *flags, *sources, "-lm", "-o", target.name]
        result = subprocess.run(command, cwd=work, capture_output=True, text=True)
        if result.returncode != 0:
            raise CompileError(f"{' '.join(command)} failed:\n{result.stderr}")
        try:
            work.rename(root)
        except OSError:          # another process built the same thing meanwhile
            if not target.exists():
                raise
    finally:
        if work.exists():
            shutil.rmtree(work, ignore_errors=True)
    return target


@functools.lru_cache(maxsize=1)
def generator_fingerprint() -> str:
    """The SHA-256 of every file of the language package (the code generator, its
    templates and support files, the rules, the link plan, the IR): what generated C can
    depend on besides the network and the options."""
    root = Path(codegen.__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts:
            digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def executable(network: ir.Network, rule: str | None = None, extra_flags: Sequence[str] = (),
               engine: str | None = None, real: str | None = None) -> Path:
    """The compiled `bnc step` driver of ``network`` (``engine``, ``real``: `codegen.generate`'s).

    A driver built before is found without generating its C again: an index in the cache,
    keyed by the network's IR (its repr: frozen dataclasses of tuples, strings and numbers),
    the options, the compiler and `generator_fingerprint`, names the build; generating is a
    tenth of `bnc step --backend c` on a 200-behavior network."""
    cc = compiler()
    key = hashlib.sha256(repr((network, rule, engine, real, tuple(extra_flags), cc, generator_fingerprint())).encode())
    index = cache_dir() / "index" / key.hexdigest()[:32]
    try:
        built = Path(index.read_text(encoding="utf-8"))
        if built.is_file():
            return built
    except OSError:
        pass
    built = build(codegen.generate(network, main=True, plan=False, rule=rule, engine=engine, real=real),
                  "exe", extra_flags)
    try:
        index.parent.mkdir(parents=True, exist_ok=True)
        partial = index.with_name(f"{index.name}.{os.getpid()}")
        partial.write_text(str(built), encoding="utf-8")
        partial.replace(index)
    except OSError:          # a read-only cache still builds; it only regenerates each time
        pass
    return built


def _plain(value: Any) -> Any:
    """A numpy value as plain JSON (`json.dumps` calls this only for what it cannot write)."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not an input value")


def _input_line(record: Mapping[str, Any]) -> str:
    """One JSON line the driver reads."""
    return json.dumps(record, default=_plain)


def stream_lines(network: ir.Network, lines: Iterable[str], rule: str | None = None,
                 extra_flags: Sequence[str] = (), engine: str | None = None,
                 real: str | None = None) -> Iterator[str]:
    """The trace lines the compiled driver prints for input ``lines``, as it prints them
    (a thread feeds the driver while the caller reads, so neither side waits on a full pipe)."""
    binary = executable(network, rule, extra_flags, engine, real)
    process = subprocess.Popen([str(binary)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, bufsize=1 << 16)

    failure: list[BaseException] = []

    def feed() -> None:
        try:
            for line in lines:
                process.stdin.write(line if line.endswith("\n") else line + "\n")
        except BrokenPipeError:
            pass
        except BaseException as exc:      # e.g. an input that fails to serialize: re-raised below
            failure.append(exc)
        finally:
            try:
                process.stdin.close()
            except BrokenPipeError:
                pass

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        for line in process.stdout:
            yield line.rstrip("\n")
    finally:
        writer.join()
        error = process.stderr.read()
        status = process.wait()
        process.stdout.close()
        process.stderr.close()
    if failure:
        raise failure[0]
    if status != 0:
        raise RuntimeError(f"compiled network failed: {error.strip()}")


def run_lines(network: ir.Network, lines: Iterable[str], rule: str | None = None,
              extra_flags: Sequence[str] = (), engine: str | None = None, real: str | None = None) -> list[str]:
    """All trace lines of `stream_lines`."""
    return list(stream_lines(network, lines, rule, extra_flags, engine, real))


def run_trace_lines(network: ir.Network, records: Iterable[Mapping[str, Any]],
                    rule: str | None = None, engine: str | None = None, real: str | None = None) -> Iterator[str]:
    """The trace lines of the compiled network, streamed as the driver prints them (the
    same bytes as the Python backend's `format_record`)."""
    return stream_lines(network, (_input_line(r) for r in records), rule, engine=engine, real=real)


def run_trace(network: ir.Network, records: Iterable[Mapping[str, Any]],
              rule: str | None = None, engine: str | None = None, real: str | None = None) -> Iterator[dict[str, Any]]:
    """The C backend of `runtime.backends`: trace records of the compiled network, streamed."""
    for line in run_trace_lines(network, records, rule, engine, real):
        yield json.loads(line)


# --- the compiled network as a shared library ---------------------------------------------

_DOUBLES = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
_BYTES = np.ctypeslib.ndpointer(dtype=np.uint8, flags="C_CONTIGUOUS")
_INTS = np.ctypeslib.ndpointer(dtype=np.intc, flags="C_CONTIGUOUS")


class CompiledNetwork:
    """The generated C of one network, compiled to a shared library and loaded.

    Thin: each method is one call into the generated flat interface (spec/c_backend.md),
    on caller-owned buffers sized by the library's own ``sizeof`` functions.
    """

    def __init__(self, network: ir.Network, rule: str | None = None, plan: bool = True,
                 extra_flags: Sequence[str] = (), engine: str | None = None, real: str | None = None):
        self.network = network
        self.generated = codegen.generate(network, plan=plan, rule=rule, engine=engine, real=real)
        self.path = build(self.generated, "shared", extra_flags)
        self.lib = ctypes.CDLL(str(self.path))
        self.prefix = prefix = self.generated.context.prefix
        self.has_planner = self.generated.context.plan is not None
        vp, c_int, c_double = ctypes.c_void_p, ctypes.c_int, ctypes.c_double
        signatures = {
            "sizeof_state": (ctypes.c_ulong, []), "sizeof_inputs": (ctypes.c_ulong, []),
            "sizeof_outputs": (ctypes.c_ulong, []),
            "init": (None, [vp]), "init_inputs": (None, [vp]),
            "inputs_from_doubles": (None, [vp, _DOUBLES]), "outputs_to_doubles": (None, [vp, _DOUBLES]),
            "perceive": (None, [vp, vp]), "spread": (c_int, [vp, vp]), "commit": (c_int, [vp, c_int]),
            "outputs_of": (None, [vp, vp, c_int, vp]), "step": (c_int, [vp, vp, vp]),
        }
        if self.generated.context.ebn is None:     # rule ebn's host calls are `runtime.c_ebn`'s
            signatures.update({
                "spread_evaluated": (c_int, [vp, _BYTES, _DOUBLES]),
                "load_state": (None, [vp, _DOUBLES, c_double, _INTS, ctypes.c_long]),
                "read_state": (None, [vp, _DOUBLES, _DOUBLES, _BYTES, _BYTES, _DOUBLES]),
            })
        if self.has_planner:
            signatures.update({
                "sizeof_planner": (ctypes.c_ulong, []), "plan": (c_int, [vp, vp, vp, vp]),
                "plan_step": (c_int, [vp, c_int]), "plan_nodes": (ctypes.c_long, [vp]),
                "plan_expanded": (ctypes.c_long, [vp]), "plan_leaves": (ctypes.c_long, [vp]),
            })
        for name, (restype, argtypes) in signatures.items():
            function = getattr(self.lib, f"{prefix}_{name}")
            function.restype, function.argtypes = restype, argtypes
            setattr(self, name, function)
        self.n_behaviors = len(network.behaviors)
        self.n_sensors = len(network.sensors)
        self.n_goals = len(network.goals)
        self.n_input_values = sum(i.type.size or 1 for i in network.inputs)
        self.array_inputs = tuple(i.type.size is not None for i in network.inputs)

    def raw(self, name: str, restype, argtypes: list) -> Any:
        """A second handle on ``NAME_name`` taking plain pointers: the per-tick calls of
        `CBackend` pass cached addresses, and ndpointer's argument checks cost more than
        a tick of compiled code."""
        function = self.lib[f"{self.prefix}_{name}"]   # a new function object, not the one above
        function.restype, function.argtypes = restype, argtypes
        return function

    def buffer(self, kind: str) -> ctypes.Array:
        """A zeroed buffer for one ``state``, ``inputs``, ``outputs`` or ``planner`` struct."""
        return ctypes.create_string_buffer(int(getattr(self, f"sizeof_{kind}")()))

    def flat_inputs(self, values: Sequence[Any]) -> np.ndarray:
        """Converted input values (declaration order, tuples for arrays) as one double each."""
        return np.array(flatten(values, self.array_inputs), dtype=np.float64).reshape(self.n_input_values)

    def load_inputs(self, buffer: ctypes.Array, values: Sequence[Any]) -> None:
        self.inputs_from_doubles(buffer, self.flat_inputs(values))


_INT_MAX = int(np.iinfo(np.intc).max)
_INDEX_CTYPES = {"unsigned char": ctypes.c_ubyte, "short": ctypes.c_short, "long": ctypes.c_long}
"""The C types of the generated tables' behavior indices (`codegen.layout.index_ctype`)."""


class CBackend:
    """The ``c`` tick backend (`runtime.tick_backend`): perception, the threshold loop and
    the `do` blocks computed by the network compiled to a shared library.  Behind `bnc run
    --backend c`, planning included: the planner's controllers run the compiled `do` code.

    Per call the work is copying into and out of numpy buffers allocated once, whose
    addresses are passed to the library as plain pointers; the compiled state remembers
    which inputs and counts it was last perceived from, so the outputs of the tick just
    spread need no second load and perception.
    """

    name = "c"

    def __init__(self, network: ir.Network, rule: str, topology: Any = None, engine: str | None = None,
                 real: str | None = None):
        self.network = network
        self.compiled = c = CompiledNetwork(network, rule, engine=engine, real=real)
        self.engine = c.generated.context.engine
        self._theta = float(network.params.theta)
        self._work, self._inputs, self._outputs = c.buffer("state"), c.buffer("inputs"), c.buffer("outputs")
        self._scratch = c.buffer("state")     # perception outside a spread, leaving the working state
        c.init(self._work)
        c.init(self._scratch)
        self._activation = np.zeros(c.n_behaviors)
        self._goals = np.zeros(c.n_goals)
        self._executable = np.zeros(c.n_behaviors, dtype=np.uint8)
        self._sensors = np.zeros(c.n_sensors, dtype=np.uint8)
        self._info = np.zeros(5)
        self._output_values = np.zeros(max(len(network.outputs), 1))
        self._load_activation = np.zeros(c.n_behaviors)
        self._counts = np.zeros(c.n_sensors, dtype=np.intc)
        self._values = np.zeros(max(c.n_input_values, 1))
        self._truths = np.zeros(c.n_sensors, dtype=np.uint8)
        self._goal_input = np.zeros(c.n_goals)
        self._zeros = np.zeros(c.n_behaviors)
        self._perceived: tuple | None = None   # (values, counts) the working state was perceived from
        self._held_counts: np.ndarray | None = None
        self._pending = False
        """The working state's counts (the compiled struct keeps them clipped to int) and
        whether it holds a spread not yet committed."""
        context = c.generated.context
        real_ctype = ctypes.c_float if context.real == "float" else ctypes.c_double
        self._select_activation = np.zeros(c.n_behaviors, dtype=real_ctype)
        self._select_listed = np.zeros(c.n_behaviors, dtype=_INDEX_CTYPES[context.behavior_type])
        self._output_kinds = tuple((o.name, o.type.base == ir.BOOL) for o in network.outputs)

        def address(thing) -> ctypes.c_void_p:
            return ctypes.c_void_p(thing.ctypes.data if isinstance(thing, np.ndarray) else ctypes.addressof(thing))
        vp, c_int, c_double, c_long = ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_long
        self._addresses = {name: address(thing) for name, thing in (
            ("work", self._work), ("scratch", self._scratch), ("inputs", self._inputs), ("outputs", self._outputs),
            ("activation", self._activation), ("goals", self._goals), ("executable", self._executable),
            ("sensors", self._sensors), ("info", self._info), ("output_values", self._output_values),
            ("load_activation", self._load_activation), ("counts", self._counts), ("values", self._values),
            ("truths", self._truths), ("goal_input", self._goal_input), ("zeros", self._zeros),
            ("select_activation", self._select_activation), ("select_listed", self._select_listed))}
        self._c_load_state = c.raw("load_state", None, [vp, vp, c_double, vp, c_long])
        self._c_inputs_from_doubles = c.raw("inputs_from_doubles", None, [vp, vp])
        self._c_read_state = c.raw("read_state", None, [vp, vp, vp, vp, vp, vp])
        self._c_spread = c.raw("spread", c_int, [vp, vp])
        self._c_spread_evaluated = c.raw("spread_evaluated", c_int, [vp, vp, vp])
        self._c_perceive = c.raw("perceive", None, [vp, vp])
        self._c_outputs_of = c.raw("outputs_of", None, [vp, vp, c_int, vp])
        self._c_outputs_to_doubles = c.raw("outputs_to_doubles", None, [vp, vp])
        self._array_inputs = c.array_inputs
        self._scalar_inputs = not any(self._array_inputs)
        self._c_select_listed = c.raw("select_listed", c_int, [vp, vp, c_int, real_ctype])
        self._c_tick = c.raw("tick", c_long, [vp])

    # --- restore: a State and inputs into the compiled buffers ------------------------------

    def _put_counts(self, counts) -> None:
        # the C side floors at 0; np.clip's Python wrapper costs more than a tick
        np.minimum(counts, _INT_MAX, out=self._counts, casting="unsafe")

    def _put_values(self, values) -> None:
        if self._scalar_inputs:
            if values:
                self._values[:len(values)] = values
            return
        self._values[:self.compiled.n_input_values] = flatten(values, self._array_inputs)

    def _restore(self, activation, theta: float, counts, tick: int, values, into: str = "work") -> None:
        """State and inputs into the compiled buffers (``activation`` None: zeros), the
        state into the working struct or ``into`` another."""
        at = self._addresses
        if activation is None:
            pointer = at["zeros"]
        else:
            self._load_activation[:] = activation
            pointer = at["load_activation"]
        self._put_counts(counts)
        self._c_load_state(at[into], pointer, theta, at["counts"], tick)
        if values is not None:
            self._put_values(values)
            self._c_inputs_from_doubles(at["inputs"], at["values"])

    def restore(self, state: State) -> None:
        self._restore(state.activation, float(state.theta), state.counts, int(state.tick), None)
        self._held_counts, self._pending = np.array(state.counts, dtype=np.int64), False
        self._perceived = None

    # --- save: the compiled state out into a Spread or a State -------------------------------

    def save(self) -> State:
        if self._held_counts is None:
            raise ValueError("nothing restored or spread yet")
        at = self._addresses
        self._c_read_state(at["work"], at["activation"], at["goals"], at["executable"], at["sensors"], at["info"])
        # a spread leaves θ after its loop beside the θ it started from; commit moves it over
        theta = float(self._info[1] if self._pending else self._info[4])
        return State(self._activation.copy(), theta, self._held_counts.copy(),
                     int(self._c_tick(at["work"])) + self._pending)

    def _save(self, state: State, winner: int, truths: np.ndarray | None, goals: np.ndarray | None,
              counts, values) -> Spread:
        """The tick just spread from ``state``; ``truths`` and ``goals`` None: the compiled
        perception's."""
        at = self._addresses
        self._c_read_state(at["work"], at["activation"], at["goals"], at["executable"], at["sensors"], at["info"])
        if truths is None:
            truths, goals = self._sensors.astype(bool), self._goals.copy()
        return Spread(state.tick + 1, float(self._info[0]), float(self._info[1]), int(self._info[2]),
                      self._activation.copy(), self._executable.astype(bool), None if winner < 0 else winner,
                      truths, goals, counts, values)

    # --- the protocol ------------------------------------------------------------------------

    def spread(self, state: State, values: tuple, counts: np.ndarray) -> Spread:
        self._restore(state.activation, float(state.theta), counts, int(state.tick), values)
        winner = self._c_spread(self._addresses["work"], self._addresses["inputs"])
        self._perceived = (values, counts)
        self._held_counts, self._pending = counts, True
        return self._save(state, winner, None, None, counts, values)

    def spread_evaluated(self, state: State, truths: np.ndarray, goals: np.ndarray,
                         counts: np.ndarray, values: tuple) -> Spread:
        self._restore(state.activation, float(state.theta), counts, int(state.tick), None)
        self._truths[:] = truths
        self._goal_input[:] = goals
        at = self._addresses
        winner = self._c_spread_evaluated(at["work"], at["truths"], at["goal_input"])
        self._perceived = None
        self._held_counts, self._pending = counts, True
        return self._save(state, winner, truths, goals, counts, values)

    def select(self, candidates: Sequence[int], values: Sequence[float], theta: float = -math.inf) -> int | None:
        n = len(candidates)
        if not n:
            return None
        self._select_listed[:n] = candidates
        self._select_activation[list(candidates)] = values
        winner = self._c_select_listed(self._addresses["select_activation"], self._addresses["select_listed"],
                                       n, theta)
        return None if winner < 0 else winner

    def _perceive(self, values, counts) -> ctypes.c_void_p:
        """The compiled state perceived from ``values`` and ``counts``: the working state
        when the last spread was (the same objects, which nothing changes), else the
        scratch state, so perception never disturbs the working state."""
        last = self._perceived
        if last is not None and last[0] is values and last[1] is counts:
            return self._addresses["work"]
        self._restore(None, self._theta, counts, 0, values, "scratch")
        self._c_perceive(self._addresses["scratch"], self._addresses["inputs"])
        self._perceived = None           # the inputs buffer holds these values now
        return self._addresses["scratch"]

    def evaluate(self, values: tuple, counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        perceived = self._perceive(values, counts)
        at = self._addresses
        self._c_read_state(perceived, at["activation"], at["goals"], at["executable"], at["sensors"], at["info"])
        return self._sensors.astype(bool), self._goals.copy()

    def outputs(self, behavior: int | None, values: tuple, counts: np.ndarray,
                truths: np.ndarray | None = None) -> dict[str, float | bool]:
        perceived = self._perceive(values, counts)
        at = self._addresses
        self._c_outputs_of(perceived, at["inputs"], -1 if behavior is None else int(behavior), at["outputs"])
        self._c_outputs_to_doubles(at["outputs"], at["output_values"])
        return {name: (bool(v) if is_bool else v)
                for (name, is_bool), v in zip(self._output_kinds, self._output_values.tolist())}


def flatten(values: Sequence[Any], array_inputs: Sequence[bool]) -> list:
    """Converted input values with each array input spread out: the one-double-per-scalar
    layout of the compiled ``inputs_from_doubles``."""
    flat: list = []
    for value, is_array in zip(values, array_inputs):
        if is_array:
            flat.extend(value)
        else:
            flat.append(value)
    return flat
