"""Plain-data files written atomically: JSON documents and pickle-free .npz archives.

A file is written to a temporary name in the same folder, flushed to disk, then renamed over the
target (`os.replace` is atomic on POSIX and Windows), so a crash never leaves a half-written file
under the real name. Archives are read with `allow_pickle=False`: a file from anyone can be
loaded without running code from it.
"""

from __future__ import annotations

import io
import json
import os
import secrets
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["atomic_write_bytes", "write_json", "write_npz", "read_json", "read_npz"]


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    """Write `data` to `path` atomically (temporary file in the same folder, then rename)."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    # Opened with mode 0666 less the umask, as any new file (mkstemp would make it private, 0600);
    # O_EXCL with a random name keeps mkstemp's guarantee that the name is ours alone.
    while True:
        tmp = target.parent / f".{target.name}.{secrets.token_hex(6)}.tmp"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            break
        except FileExistsError:
            continue
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_json(path: str | Path, document: Any) -> None:
    """Write a JSON document atomically."""
    atomic_write_bytes(path, json.dumps(document, indent=1, sort_keys=True).encode("utf-8"))


def write_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """Write numeric arrays as a compressed .npz atomically (object arrays are refused)."""
    for name, array in arrays.items():
        if np.asarray(array).dtype == object:
            raise TypeError(f"array {name!r} has dtype object; only plain numeric arrays are saved")
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    atomic_write_bytes(path, buffer.getvalue())


def read_json(path: str | Path) -> Any:
    """Read a JSON document, with an error that names the file when it is missing or corrupt."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} does not exist") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"{path} is not a valid JSON file: {exc}") from None


def read_npz(path: str | Path) -> dict[str, np.ndarray]:
    """Read every array of a .npz without pickle, naming the file when it is missing or corrupt."""
    try:
        with np.load(Path(path), allow_pickle=False) as archive:
            return {name: archive[name] for name in archive.files}
    except FileNotFoundError:
        raise FileNotFoundError(f"{path} does not exist") from None
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"{path} is not a valid .npz archive of plain arrays: {exc}") from None
