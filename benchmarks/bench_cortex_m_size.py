"""Flash and RAM of the generated network on Cortex-M, beside `bnc compile --report`.

For the Khepera network (with and without its behavior search tree) and the random
1,000-behavior networks of the other benchmarks, builds ``NAME.c`` with
``arm-none-eabi-gcc -std=c99 -Os`` for Cortex-M4F and Cortex-M3 and reads
``arm-none-eabi-size``: the network's code and constant tables (text; it has no data
and no bss, owning no storage), the caller-owned structs' sizes in the target's ABI
(a probe file's objects sized by ``sizeof``, read back with ``arm-none-eabi-nm``), and the
whole bare-metal harness of `bnc compile --target cortex-m` over one tick (flash = text +
data; RAM = data + bss, the structs included; the stack comes on top).  `--report`'s
figures use this machine's ABI (x86-64: 8-byte ``long``), so they can differ from the
target's by padding.  Prints a Markdown table (spec/c_backend.md section 11).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bndsl  # noqa: E402
from bndsl import codegen, ir  # noqa: E402
from bndsl.codegen import cortex_m  # noqa: E402
from bndsl.codegen.report import sizes  # noqa: E402
from bench_interpreter import random_network  # noqa: E402

CC = "arm-none-eabi-gcc"
CPUS = {
    "M4F": ("-mcpu=cortex-m4", "-mthumb", "-mfloat-abi=hard", "-mfpu=fpv4-sp-d16"),
    "M3": ("-mcpu=cortex-m3", "-mthumb"),
}
FLAGS = ("-std=c99", "-Os", "-ffunction-sections", "-fdata-sections")


def size(path: Path) -> tuple[int, int, int]:
    """text, data, bss of an object or executable."""
    out = subprocess.run(["arm-none-eabi-size", str(path)], capture_output=True, text=True, check=True).stdout
    text, data, bss = out.splitlines()[1].split()[:3]
    return int(text), int(data), int(bss)


def struct_sizes(directory: Path, prefix: str, plan: bool, cpu: tuple[str, ...]) -> dict[str, int]:
    """sizeof of the caller-owned structs on the target."""
    names = ["state", "inputs", "outputs"] + (["planner"] if plan else [])
    probe = directory / "probe.c"
    probe.write_text(f'#include "{prefix}.h"\n' + "".join(f"{prefix}_{n} probe_{n};\n" for n in names))
    subprocess.run([CC, *FLAGS, *cpu, "-fno-common", "-c", "probe.c", "-o", "probe.o"], cwd=directory, check=True)
    out = subprocess.run(["arm-none-eabi-nm", "-S", str(directory / "probe.o")], capture_output=True, text=True,
                         check=True).stdout
    found = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3].startswith("probe_"):
            found[parts[3][len("probe_"):]] = int(parts[1], 16)
    return found


def measure(network: ir.Network, plan: bool, scratch: Path) -> dict:
    generated = codegen.generate(network, plan=plan, harness=cortex_m.input_table(network, []))
    directory = scratch / f"{network.name}-{plan}"
    generated.write(directory)
    report = sizes(generated.context)
    ram = sum(v for k, v in report.items() if not k.startswith("table:"))
    rom = sum(v for k, v in report.items() if k.startswith("table:"))
    row = {"report_ram": ram, "report_rom": rom}
    prefix = generated.context.prefix
    for name, cpu in CPUS.items():
        subprocess.run([CC, *FLAGS, *cpu, "-c", f"{prefix}.c", "-o", f"{prefix}.o"], cwd=directory, check=True)
        row[f"{name}_text"] = size(directory / f"{prefix}.o")[0]
        row[f"{name}_structs"] = sum(struct_sizes(directory, prefix, plan and network.plan is not None, cpu).values())
        subprocess.run([CC, *FLAGS, *cpu, "-Wl,--gc-sections", "-nostartfiles", "-T", "cortex_m.ld",
                        "cortex_m_startup.c", "harness.c", f"{prefix}.c", "-lm", "-o", "harness.elf"],
                       cwd=directory, check=True)
        text, data, bss = size(directory / "harness.elf")
        row[f"{name}_flash"], row[f"{name}_ram"] = text + data, data + bss
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="accepted for make bench; sizes take no time")
    parser.parse_args(argv)
    if shutil.which(CC) is None:
        print(f"bench_cortex_m_size: no {CC}, skipped")
        return 0
    khepera = bndsl.load(HERE.parent / "examples" / "khepera.bn")
    networks = [("Khepera, with its b2/d8 tree", khepera, True), ("Khepera, `--no-plan`", khepera, False),
                ("random 1,000 behaviors (mkc)", random_network(1000, rule="mkc"), False),
                ("random 1,000 behaviors (maes89)", random_network(1000, rule="maes89"), False)]
    print("| network | `--report` RAM | `--report` ROM | NAME.o text M4F / M3 | structs on Cortex-M "
          "| harness flash M4F / M3 | harness RAM M4F / M3 |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory(prefix="bench_cortex_m-") as scratch:
        for label, network, plan in networks:
            r = measure(network, plan, Path(scratch))
            print(f"| {label} | {r['report_ram']:,} | {r['report_rom']:,} | {r['M4F_text']:,} / {r['M3_text']:,} "
                  f"| {r['M4F_structs']:,} | {r['M4F_flash']:,} / {r['M3_flash']:,} "
                  f"| {r['M4F_ram']:,} / {r['M3_ram']:,} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
