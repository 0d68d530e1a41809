"""cimp's sparse LDLᵀ linear solver for IPOPT (``linear_solver: ldl``).

IPOPT spends most of a small NLP's iteration in MUMPS: on the HyL jump (N = 50, a
1 122-row KKT matrix) a MUMPS factorization takes about 2 ms, 1.8 µs per row, where a plain
sparse LDLᵀ of the same matrix takes about 0.12 ms (``docs/speed.md``). ``ldl.c``, next to
this module, is such a factorization behind the calling convention of HSL's MA27 (only
the interface; no HSL code), so IPOPT loads it through its ``hsllib`` option with
``linear_solver ma27``:

* ordering: minimum degree, a zero-diagonal node (a constraint row) eligible only once a
  neighbour is eliminated; computed at the first factorization of a solve, and reused by
  later solves of the same pattern with the same zero diagonal (the newest 8 are kept);
* factorization without pivoting; a pivot below 1e-6 x IPOPT's pivot tolerance times the
  largest entry of its row counts as zero and the matrix is reported singular, so IPOPT
  regularizes it (as it does for MUMPS); the inertia is the sign count of D.

The library is compiled once with the system C compiler into the cache folder
(``$CIMP_CACHE_DIR``, else ``~/.cache/cimp``, sub-folder ``ldl/``), under the SHA-256 of the
source, the compiler flags and the platform, and replaced atomically, so concurrent processes see a
whole library or none. Without a C compiler (or if it fails) IPOPT uses MUMPS, with one
warning per process.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
import tempfile
import threading
import warnings
from pathlib import Path

#: the C source of the factorization
SOURCE = Path(__file__).with_name("ldl.c")
#: compiler flags
FLAGS = ["-O2", "-fPIC", "-shared"]
#: link flags (after the source)
LIBS = ["-lm", "-lpthread"]

_LOCK = threading.Lock()
_PATH: Path | None = None
_FAILED = False


def library_path() -> Path:
    """Where the compiled library of this source and these flags lives in the cache."""
    from cimp.core.compiled import cache_dir

    h = hashlib.sha256(SOURCE.read_bytes())
    # the machine too: a cache folder shared by hosts of two architectures holds one each
    h.update(("\0" + " ".join(FLAGS + LIBS) + f"\0{sys.platform}\0{platform.machine()}").encode())
    return cache_dir() / "ldl" / f"ldl-{h.hexdigest()[:24]}.so"


def library() -> Path | None:
    """The compiled library (compiled into the cache on first use), or None without a
    working C compiler (one warning per process)."""
    global _PATH, _FAILED
    with _LOCK:
        if _PATH is not None and _PATH.is_file():
            return _PATH
        if _FAILED:
            return None
        path = library_path()
        if path.is_file() and not _intact(path):  # damaged (a disk fault, a hand edit)
            path.unlink(missing_ok=True)
        if not path.is_file():
            try:
                _compile(path)
                if not _loads(path):
                    raise OSError(f"the compiled library {path} does not load")
            except (OSError, subprocess.CalledProcessError) as exc:
                _FAILED = True
                detail = getattr(exc, "stderr", None) or str(exc)
                if isinstance(detail, bytes):
                    detail = detail.decode(errors="replace")
                warnings.warn(
                    "linear_solver 'ldl': cannot compile cimp's LDL factorization "
                    f"({str(detail).strip().splitlines()[-1] if str(detail).strip() else exc}); "
                    "IPOPT uses MUMPS",
                    RuntimeWarning,
                    stacklevel=3,
                )
                return None
        _PATH = path
        return path


#: the first bytes of a shared library: ELF, and Mach-O (both byte orders, 32 and 64 bit)
_MAGIC = (b"\x7fELF", b"\xcf\xfa\xed\xfe", b"\xce\xfa\xed\xfe", b"\xfe\xed\xfa\xcf")


def _intact(path: Path) -> bool:
    """Whether the file at ``path`` starts like a shared library. (Loading it is no test
    once this process has loaded a library of that name: the loader hands back the one it
    holds.)"""
    try:
        with open(path, "rb") as f:
            head = f.read(4)
        return head in _MAGIC or head[:2] == b"MZ"  # ... or a PE (Windows) library
    except OSError:
        return False


def _loads(path: Path) -> bool:
    """Whether ``path`` loads as a shared library with MA27's four entry points."""
    import ctypes

    try:
        lib = ctypes.CDLL(str(path))
        return all(hasattr(lib, f"ma27{c}d_") for c in "iabc")
    except OSError:
        return False


def _compile(path: Path) -> None:
    from cimp.core.compiled import compiler

    cc = compiler()
    if cc is None:
        raise OSError("no C compiler found ($CC, cc, gcc, clang)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".build-", suffix=".so")
    os.close(fd)
    try:
        subprocess.run(
            [cc, *FLAGS, str(SOURCE), "-o", tmp, *LIBS],
            check=True,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
        )
        os.replace(tmp, path)  # other processes see a whole library or none
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def ipopt_options() -> dict:
    """IPOPT's options that select this library (MA27's interface), or ``{}`` (MUMPS) when
    it cannot be compiled."""
    path = library()
    if path is None:
        return {}
    return {"linear_solver": "ma27", "hsllib": str(path)}


def entries() -> list[dict]:
    """The compiled libraries in the cache: ``{path, size}``."""
    from cimp.core.compiled import cache_dir

    folder = cache_dir() / "ldl"
    if not folder.is_dir():
        return []
    return [{"path": str(p), "size": p.stat().st_size} for p in sorted(folder.glob("*.so"))]


def clear() -> int:
    """Remove the compiled libraries (and interrupted builds); return how many were removed."""
    global _PATH
    from cimp.core.compiled import cache_dir

    folder = cache_dir() / "ldl"
    n = 0
    if folder.is_dir():
        for p in folder.glob("*.so"):
            p.unlink(missing_ok=True)
            n += not p.name.startswith(".")
        for p in folder.glob(".build-*"):
            p.unlink(missing_ok=True)
    with _LOCK:
        _PATH = None
    return n
