"""The machine and library versions recorded beside every benchmark figure."""

from __future__ import annotations

import os
import platform


def machine_info() -> dict:
    """CPU model, core count, OS, Python and the versions of casadi, IPOPT and pinocchio."""
    import casadi
    import pinocchio

    cpu = platform.processor() or ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "ipopt": ipopt_version(),
        "pinocchio": pinocchio.__version__,
    }


def ipopt_version() -> str:
    """IPOPT's version as reported by the library casadi loads (or a note if unknown)."""
    import casadi

    try:
        import ctypes
        import glob

        lib = glob.glob(os.path.join(os.path.dirname(casadi.__file__), "libipopt*.so*"))
        if lib:
            handle = ctypes.CDLL(lib[0])
            fn = handle.GetIpoptVersion
            major, minor, rel = ctypes.c_int(), ctypes.c_int(), ctypes.c_int()
            fn(ctypes.byref(major), ctypes.byref(minor), ctypes.byref(rel))
            return f"{major.value}.{minor.value}.{rel.value}"
    except (OSError, AttributeError):
        pass
    return f"bundled with casadi {casadi.__version__}"
