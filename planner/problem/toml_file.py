"""Reading one of our TOML files (a problem or a mission file) safely: a regular file (a FIFO, a
device or a directory is refused without being read), of bounded size and key depth, so no input
makes the reader hang; :class:`ProblemError` naming the file otherwise."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path
from typing import Any

from robot.core.checks import file_kind, special_file

from .errors import ProblemError

#: A problem file larger than this [bytes] is refused before parsing (the shipped ones are ~2 kB).
MAX_FILE_BYTES = 1 << 20
#: Dotted keys and table headers deeper than this are refused before parsing.
MAX_KEY_DEPTH = 32


def read_toml(path: str | Path) -> dict[str, Any]:
    """The parsed contents of a TOML file of ours (a problem or a mission file): a regular file of
    bounded size and depth; :class:`ProblemError` naming the file otherwise."""
    p = Path(path)
    src = str(path)
    text = _read(p, src)
    _check_depth(text, src)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ProblemError(src, "", f"TOML syntax error: {exc}") from None
    except RecursionError:
        raise ProblemError(src, "", "TOML nested too deeply to read") from None


def _read(p: Path, src: str) -> str:
    """The file's text, bounded; a FIFO, a device or a directory is refused without being read
    (opened without blocking, then looked at: a FIFO swapped in after the look cannot hang it)."""
    _regular(special_file(p), src)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
    except FileNotFoundError:
        raise ProblemError(src, "", "no such file") from None
    except OSError as exc:
        raise ProblemError(src, "", f"cannot read ({exc.strerror})") from None
    try:
        with open(fd, encoding="utf-8") as fh:
            st = os.fstat(fh.fileno())
            _regular(file_kind(st.st_mode), src)
            if st.st_size > MAX_FILE_BYTES:
                raise ProblemError(src, "", f"{st.st_size:,} bytes is too large for a problem file (expected at most "
                                   f"{MAX_FILE_BYTES:,})")
            text = fh.read(MAX_FILE_BYTES + 1)
    except UnicodeDecodeError as exc:
        raise ProblemError(src, "", f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ProblemError(src, "", f"cannot read ({exc.strerror})") from None
    if len(text) > MAX_FILE_BYTES:
        raise ProblemError(src, "", f"too large for a problem file (expected at most {MAX_FILE_BYTES:,} bytes)")
    return text.removeprefix("\ufeff")  # a UTF-8 byte-order mark, as some editors write


def _regular(kind: str, src: str) -> None:
    if kind:
        raise ProblemError(src, "", f"is {kind}, not a regular file (expected a TOML problem file)")


_STRINGS = re.compile(r'"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'')


def _check_depth(text: str, src: str) -> None:
    """Refuse dotted keys, table headers and inline nesting deeper than :data:`MAX_KEY_DEPTH`
    before ``tomllib`` sees them (it takes seconds to minutes on thousands of levels)."""
    for n, line in enumerate(text.splitlines(), 1):
        bare = _STRINGS.sub('""', line).split("#", 1)[0]
        head = bare.split("=", 1)[0] if "=" in bare else bare
        depth = max(head.count("."), bare.count("{"), bare.count("[") - 2)
        if depth > MAX_KEY_DEPTH:
            raise ProblemError(src, "", f"line {n}: keys or tables nested {depth} levels deep "
                               f"(expected at most {MAX_KEY_DEPTH})")
