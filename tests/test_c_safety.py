"""Static checks of the generated C with pycparser: no heap, no variable-length arrays.

The generated files are parsed as C (system headers replaced by a small prelude of the
declarations they use, then run through ``cc -E``); the walk fails on any call to
malloc/calloc/realloc/free (or alloca) and on any array whose size is not an integer
constant expression built from literals and enum constants.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

import bndsl
from bndsl import codegen
from bndsl.runtime import c_backend

pycparser = pytest.importorskip("pycparser")
from pycparser import c_ast  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent

PRELUDE = """
typedef unsigned long size_t;
typedef struct bn_FILE FILE;
extern FILE *stdin; extern FILE *stdout; extern FILE *stderr;
int getc(FILE *); int putchar(int); int fputs(const char *, FILE *); int printf(const char *, ...);
int fprintf(FILE *, const char *, ...); int snprintf(char *, size_t, const char *, ...);
FILE *fopen(const char *, const char *); int fclose(FILE *); int fflush(FILE *);
double strtod(const char *, char **); int atoi(const char *); void exit(int);
int strcmp(const char *, const char *); double fabs(double); int signbit_(double);
#define NAN (0.0 / 0.0)
#define HUGE_VAL (1e308 * 10.0)
#define INT_MAX 2147483647
#define FLT_EVAL_METHOD 0
#define FLT_RADIX 2
#define DBL_MANT_DIG 53
#define DBL_MAX_EXP 1024
#define INT_MIN (-2147483647 - 1)
#define EOF (-1)
#define signbit(x) signbit_(x)
"""

BANNED = {"malloc", "calloc", "realloc", "free", "alloca", "aligned_alloc"}


def parse(files: dict[str, str], name: str) -> c_ast.FileAST:
    if not c_backend.available():
        pytest.skip("no C compiler for the preprocessor")

    def expand(text: str) -> str:
        text = re.sub(r'^#include <[^>]*>\s*$', "", text, flags=re.M)
        return re.sub(r'^#include "([^"]*)"\s*$', lambda m: expand(files[m.group(1)]), text, flags=re.M)

    source = PRELUDE + expand(files[name])
    result = subprocess.run([c_backend.compiler(), "-E", "-P", "-undef", "-nostdinc", "-x", "c", "-"],
                            input=source, capture_output=True, text=True, check=True)
    return pycparser.CParser().parse(result.stdout, name)


class Checker(c_ast.NodeVisitor):
    def __init__(self) -> None:
        self.enumerators: set[str] = set()
        self.calls: set[str] = set()
        self.arrays = 0
        self.problems: list[str] = []

    def visit_Enumerator(self, node):
        self.enumerators.add(node.name)
        self.generic_visit(node)

    def visit_FuncCall(self, node):
        if isinstance(node.name, c_ast.ID):
            self.calls.add(node.name.name)
        self.generic_visit(node)

    def constant(self, node) -> bool:
        if isinstance(node, c_ast.Constant):
            return node.type in ("int", "long", "unsigned int", "unsigned long") or node.value.rstrip("uUlL").isdigit()
        if isinstance(node, c_ast.ID):
            return node.name in self.enumerators
        if isinstance(node, c_ast.BinaryOp):
            return self.constant(node.left) and self.constant(node.right)
        if isinstance(node, c_ast.UnaryOp):
            return node.op == "sizeof" or self.constant(node.expr)
        if isinstance(node, c_ast.TernaryOp):
            return all(self.constant(n) for n in (node.cond, node.iftrue, node.iffalse))
        return False

    def visit_ArrayDecl(self, node):
        self.arrays += 1
        if node.dim is None or not self.constant(node.dim):
            self.problems.append(f"array without a constant size at {node.coord}")
        self.generic_visit(node)


def networks():
    yield bndsl.load(ROOT / "examples" / "khepera.bn"), None
    yield bndsl.load(ROOT / "examples" / "two_handed_robot.bn"), "maes89"
    import sys

    sys.path.insert(0, str(Path(__file__).parent))
    from test_c_backend import weird_network

    yield weird_network(), None
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_interpreter import random_network

    yield random_network(60, seed=4), "mkc"   # the list-walking loop, pairs sharing several sensors



@pytest.mark.parametrize("index", range(4))
def test_generated_code_uses_no_heap_and_no_vla(index: int):
    network, rule = list(networks())[index]
    generated = codegen.generate(network, main=True, rule=rule)
    for name in generated.files:
        if not name.endswith(".c"):
            continue
        checker = Checker()
        checker.visit(parse(generated.files, name))
        assert checker.arrays >= (2 if name in codegen.DRIVER_SUPPORT else 4), name
        assert not checker.calls & BANNED, (name, checker.calls & BANNED)
        assert not checker.problems, (name, checker.problems)
        if name not in generated.driver_files:
            assert checker.calls <= {"fabs"} | {f for f in checker.calls if f.startswith(generated.context.prefix + "_")}


def test_the_checker_catches_heap_calls_and_vlas():
    files = {"bad.c": "void *malloc(size_t); void f(int n) { double x[n]; int y[3]; void *p = malloc(n); (void)x; (void)y; (void)p; }"}
    checker = Checker()
    checker.visit(parse(files, "bad.c"))
    assert checker.calls & BANNED == {"malloc"}
    assert len(checker.problems) == 1 and checker.arrays == 2
