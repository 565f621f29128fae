"""Struct fields and constant tables as data, so one description drives both the C text and
`bnc compile --report`.

The templates render `Field` and `Table` lists verbatim; the report computes the same lists'
sizes with `ctypes`, which lays structs out by the host's C ABI, so the numbers it prints are
what ``sizeof`` says on this machine (a test checks them against the compiled library).
Arrays never have length zero (C forbids it): an empty list gets one unused slot.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass

CTYPES = {
    "double": ctypes.c_double,
    "float": ctypes.c_float,
    "int": ctypes.c_int,
    "long": ctypes.c_long,
    "unsigned char": ctypes.c_ubyte,
    "unsigned short": ctypes.c_ushort,
    "signed char": ctypes.c_byte,
    "short": ctypes.c_short,
}


@dataclass(frozen=True)
class Field:
    """``ctype name[length]`` (``length`` None for a scalar) with a one-line comment."""

    ctype: str
    name: str
    length: int | None = None
    comment: str = ""

    @property
    def declarator(self) -> str:
        return self.name if self.length is None else f"{self.name}[{max(self.length, 1)}]"


@dataclass(frozen=True)
class Table:
    """``static const ctype name[] = {values}``: values already spelled in C."""

    ctype: str
    name: str
    values: tuple[str, ...]
    comment: str = ""

    @property
    def length(self) -> int:
        return max(len(self.values), 1)

    @property
    def initializer(self) -> str:
        return ", ".join(self.values) if self.values else "0"

    @property
    def size(self) -> int:
        return self.length * ctypes.sizeof(CTYPES[self.ctype])


def index_ctype(largest: int) -> str:
    """The smallest type that holds every value in ``0 .. largest``; all promote to int."""
    if largest < 256:
        return "unsigned char"
    if largest < 32768:
        return "short"
    return "long"


def signed_ctype(smallest: int, largest: int) -> str:
    """The smallest signed type that holds ``smallest .. largest``."""
    if -128 <= smallest and largest < 128:
        return "signed char"
    if -32768 <= smallest and largest < 32768:
        return "short"
    return "long"


def struct_type(name: str, fields: list[Field], nested: dict | None = None) -> type[ctypes.Structure]:
    """A ctypes mirror of a generated struct (same members, same order, same types);
    ``nested`` maps the names of generated struct types to their ctypes mirrors."""
    members = []
    types = {**CTYPES, **(nested or {})}
    for f in fields:
        base = types[f.ctype]
        members.append((f.name, base if f.length is None else base * max(f.length, 1)))
    return type(name, (ctypes.Structure,), {"_fields_": members})


def struct_size(fields: list[Field], nested: dict | None = None) -> int:
    return ctypes.sizeof(struct_type("_sized", fields, nested))
