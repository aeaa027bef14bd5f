"""Where commands write: overwrite checks for output files, ``-`` for standard output, staged folders."""

from __future__ import annotations

import datetime
import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

STDOUT = "-"


def stamp(command: str) -> str:
    """The line that opens a generated Markdown table: the command and the date that made it."""
    return f"_Made by `{command}` on {datetime.date.today().isoformat()}._\n\n"


class OutputError(ValueError):
    """An output path that cannot or may not be written; the message names it."""


def check_section_free(path: Path, holds: Callable[[Any], bool], what: str, force: bool) -> None:
    """Before (re)writing one section of a YAML file of tuned values that keeps its other sections:
    without ``force``, refuse the section ``holds(data)`` finds there and a file that is not YAML; a path
    that is not a regular file is checked as :func:`check_output_files` checks outputs."""
    if not path.is_file():
        check_output_files([path], force)
        return
    if force:
        return
    import yaml

    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise OutputError(f"{path} is not valid YAML ({exc}); fix or remove it") from None
    if holds(data):
        raise OutputError(f"{path} already holds values tuned on {what}; add --force to replace them (the file's "
                          f"other sections are kept)")


def check_output_files(paths: Sequence[str | Path], force: bool, stdout_ok: bool = False) -> None:
    """Check every output before anything is written: a folder or a missing folder is refused, an
    existing regular file needs ``force`` (nothing is lost silently), and a device such as /dev/null
    or a pipe is written as it is. ``-`` means standard output where ``stdout_ok``."""
    for raw in paths:
        if str(raw) == STDOUT:
            if not stdout_ok:
                raise OutputError("'-' (standard output) works only for a CSV output")
            continue
        path = Path(raw)
        if path.is_dir():
            raise OutputError(f"{path} is a folder; give a file name")
        parent = path.parent if str(path.parent) else Path(".")
        if not parent.is_dir():
            raise OutputError(f"cannot write {path}: folder {parent} does not exist")
        if path.exists():
            if path.is_file() and not force:
                raise OutputError(f"{path} exists; pass --force to overwrite it")
            if not os.access(path, os.W_OK):
                raise OutputError(f"cannot write {path}: permission denied")
        elif not os.access(parent, os.W_OK):
            raise OutputError(f"cannot write {path}: folder {parent} is not writable")


@contextmanager
def open_output(path: str | Path) -> Iterator[IO[str]]:
    """A text stream for an output checked by :func:`check_output_files` (``-``: standard output)."""
    if str(path) == STDOUT:
        yield sys.stdout
        sys.stdout.flush()
        return
    with open(path, "w", newline="") as fh:
        yield fh


def check_output_folder(out: str | Path, force: bool) -> None:
    """An output folder may be written unless it is a file, or holds something and ``force`` is not set.
    Commands that run for minutes call this first, so a taken folder fails before the work starts."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"output folder {out} exists and is not a folder")
    if out.is_dir() and any(out.iterdir()) and not force:
        raise OutputError(f"output folder {out} exists and is not empty; pass --force to replace it")


@contextmanager
def staged_folder(out: str | Path, force: bool) -> Iterator[Path]:
    """A fresh folder beside ``out`` to write into; moved into place when the block ends without an
    error, removed otherwise, so a failure never leaves a half-written folder that looks complete.
    An existing non-empty ``out`` needs ``force``."""
    out = Path(out)
    check_output_folder(out, force)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise OutputError(f"cannot create output folder {out}: {exc.strerror}") from None
    try:
        yield tmp
        if out.exists():
            shutil.rmtree(out)
        tmp.replace(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
