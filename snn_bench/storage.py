"""Files the harness writes: one atomic writer, and JSON in and out.

Every file of a run folder and every leaderboard file is written by :func:`write_bytes`: the
data goes into a new file beside the target (same folder, so the rename cannot cross file
systems), is flushed to disk, and replaces the target with ``os.replace``. A reader sees the old
file or the new one, never a part, and a killed writer leaves at most a hidden ``.*.tmp`` file.

Mode: a new file gets what ``open()`` would give it, ``0o666`` less the process's umask (0644
under the usual umask 022: readable by the group that shares a results folder); a file that is
replaced keeps its own mode.
"""

from __future__ import annotations

import json
import math
import os
import secrets
import stat
from collections.abc import Mapping
from pathlib import Path
from typing import Any


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Replace ``path`` with ``data`` atomically (module docstring: temp file, fsync, rename;
    the umask's mode for a new file, the old mode for a replaced one)."""
    path = Path(path)
    mode = stat.S_IMODE(path.stat().st_mode) if path.exists() else None
    while True:
        temp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
        try:
            handle = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
    try:
        with os.fdopen(handle, "wb") as file:
            file.write(data)
            file.flush()
            os.fsync(file.fileno())
        if mode is not None:
            os.chmod(temp, mode)
        os.replace(temp, path)
    except BaseException:
        temp.unlink(missing_ok=True)
        raise


def write_text(path: str | os.PathLike, text: str) -> None:
    """:func:`write_bytes` of ``text`` in UTF-8."""
    write_bytes(path, text.encode("utf-8"))


def write_json(path: str | os.PathLike, data: Any, indent: int = 1) -> None:
    """:func:`write_bytes` of ``data`` as JSON (no NaN: see :func:`json_safe`)."""
    text = json.dumps(data, indent=indent, allow_nan=False, ensure_ascii=False) + "\n"
    write_text(path, text)


def read_json(path: str | os.PathLike) -> Any:
    """The JSON in ``path``."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


def json_safe(value: Any) -> Any:
    """``value`` with numpy scalars/arrays turned into plain JSON types and non-finite floats
    into None (JSON has no NaN)."""
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if hasattr(value, "tolist") and hasattr(value, "dtype"):  # numpy arrays and scalars
        return json_safe(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value
