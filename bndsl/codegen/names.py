"""Source names → C identifiers that are valid, unique and cannot inject code.

A `.bn` name reaches C in three places: as a global identifier (types, functions, enum
constants, all prefixed with the network's name), as a struct member (scoped by its struct,
so unprefixed and readable), and as text inside string literals (the trace's JSON keys).
Each has its own danger: a global may collide after upper-casing (``foo`` / ``FOO``), a
member may be a C keyword or an object-like macro of a header the code includes (``NAN``,
``stdin``, ``errno``), and a string may contain quotes, backslashes or ``??`` trigraphs.
`Namer` makes every global unique in one namespace and every member unique within its
struct; `c_string` escapes text for a C string literal.

Across networks, globals are kept apart by `c_prefix`: every global of a network is
``PREFIX_`` followed by a word that starts with a letter, and the prefixes are chosen so
that no identifier can be read as two different prefixes followed by such words (the
proof is in `c_prefix`'s docstring).  Two generated networks therefore always link into
one program, whatever their names, and their files never overwrite each other or the
driver (`main.c`).
"""

from __future__ import annotations

import json
import re

C_KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern float for goto
    if inline int long register restrict return short signed sizeof static struct switch
    typedef union unsigned void volatile while _Bool _Complex _Imaginary""".split()
)

# Object-like macros and identifiers of the headers the generated files include (math.h,
# stdio.h, stdlib.h, string.h, stddef.h, limits.h): a member with one of these names would
# be rewritten by the preprocessor.
RESERVED = C_KEYWORDS | frozenset(
    """NAN INFINITY HUGE_VAL HUGE_VALF HUGE_VALL FP_NAN FP_INFINITE FP_ZERO FP_NORMAL
    FP_SUBNORMAL FP_ILOGB0 FP_ILOGBNAN MATH_ERRNO MATH_ERREXCEPT math_errhandling
    FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL stdin stdout stderr EOF BUFSIZ FILENAME_MAX
    FOPEN_MAX L_tmpnam TMP_MAX SEEK_SET SEEK_CUR SEEK_END NULL EXIT_SUCCESS EXIT_FAILURE
    RAND_MAX MB_CUR_MAX errno offsetof CHAR_BIT SCHAR_MIN SCHAR_MAX UCHAR_MAX CHAR_MIN
    CHAR_MAX MB_LEN_MAX SHRT_MIN SHRT_MAX USHRT_MAX INT_MIN INT_MAX UINT_MAX LONG_MIN
    LONG_MAX ULONG_MAX LLONG_MIN LLONG_MAX ULLONG_MAX _IOFBF _IOLBF _IONBF assert main
    bool true false""".split()
)

_INVALID = re.compile(r"[^A-Za-z0-9_]")


def sanitize(name: str) -> str:
    """A C identifier spelled like ``name``: invalid characters become ``_``, and a name
    that would be reserved (leading digit or underscore, empty) gets an ``n`` in front."""
    text = _INVALID.sub("_", name)
    if not text or text[0].isdigit() or text[0] == "_":
        text = "n" + text
    return text


_PLAIN = re.compile(r"[a-z][a-z0-9]*(?:_[a-z0-9]+)*")

FILE_STEMS = frozenset({"main", "harness"})
"""Stems of the files the compiler writes besides the network's own that a prefix could
spell (``main.c``, the Cortex-M ``harness.c``; names with single underscores, such as
``cortex_m_startup.c``, no prefix can spell)."""


def c_prefix(name: str) -> str:
    """The prefix of every C global, and the stem of the file names, of network ``name``.

    A name of lower-case words joined by single underscores keeps its spelling with each
    underscore doubled (``khepera`` → ``khepera``, ``blocks_world`` → ``blocks__world``);
    any other name (upper-case letters, leading, trailing or doubled underscores, a
    leading digit, a file stem the compiler writes) is spelt as such a plain part, then
    ``____`` and the hexadecimal UTF-8 bytes of the name (``Robot`` →
    ``robot____526f626f74``).

    Why it cannot collide: every prefix starts with a letter, has no upper-case letter,
    does not end in ``_`` and holds underscores only in runs of even length, while an
    identifier is ``prefix + "_" + word`` with the word starting with a letter.  Reading an
    identifier from the left, the first run of an odd number of underscores is therefore
    the separator, so the identifier determines its prefix (upper-casing keeps this, the
    prefix having no upper-case letter).  Plain prefixes have runs of exactly two; the
    others have one run of four followed by hexadecimal digits only, which spell the
    name: so the prefix determines the name.
    """
    if not name:
        raise ValueError("a network needs a name")
    if _PLAIN.fullmatch(name) and name not in FILE_STEMS:
        return name.replace("_", "__")
    words = [w for w in re.split(r"[^a-z0-9]+", name.lower()) if w]
    while words and words[0][0].isdigit():
        words.pop(0)
    plain = "__".join(words)[:32].rstrip("_") or "n"
    return f"{plain}____{name.encode('utf-8').hex()}"


class Namer:
    """Hands out unique identifiers within one namespace.

    ``reserved`` names are never handed out; a clash gets ``_2``, ``_3`` … appended,
    deterministically in the order names are requested (declaration order)."""

    def __init__(self, reserved: frozenset[str] = RESERVED) -> None:
        self._used: set[str] = set(reserved)

    def take(self, wanted: str) -> str:
        base = sanitize(wanted)
        name, n = base, 1
        while name in self._used:
            n += 1
            name = f"{base}_{n}"
        self._used.add(name)
        return name


def member_names(names: list[str]) -> list[str]:
    """Struct member identifiers for ``names``, unique within the struct."""
    namer = Namer()
    return [namer.take(n) for n in names]


def c_string(text: str) -> str:
    """``text`` as a C string literal; only printable ASCII passes unescaped, and ``?`` is
    escaped so that no trigraph can form."""
    out = []
    for ch in text:
        code = ord(ch)
        if ch in '"\\?':
            out.append("\\" + ch)
        elif 32 <= code < 127:
            out.append(ch)
        else:
            for byte in ch.encode("utf-8"):
                out.append(f"\\{byte:03o}")
    return '"' + "".join(out) + '"'


def json_key(name: str) -> str:
    """The bytes Python's ``json.dumps`` writes for ``name`` (quotes included), as a C
    string literal, so the C trace spells names exactly as the interpreter's."""
    return c_string(json.dumps(name))
