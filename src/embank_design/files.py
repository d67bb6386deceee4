"""Writing result files whole or not at all (a killed run never leaves half a file)."""

from __future__ import annotations

from pathlib import Path


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write `text` to a temporary file beside `path`, then replace `path` with it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)
    return path


def check_out_dir(path: str | Path, name: str = "out") -> Path:
    """Make sure `path` is (or can be made) a writable directory before any work is done;
    raise ValueError naming the option and its value otherwise."""
    import os
    import tempfile

    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{name}={str(p)!r} is an existing file; valid: a directory (new or existing)")
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=p, prefix=".write-test-")
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{name}={str(p)!r} cannot be written ({exc.strerror or exc}); "
                         "valid: a directory you can write to") from None
    return p
