"""Helper Python processes that cimp starts itself (the plot worker of ``cimp plan``, the
background compiler of :mod:`cimp.core.compiled`)."""

from __future__ import annotations

import sys
from pathlib import Path

#: the folder that holds the ``cimp`` package this process imported
ROOT = str(Path(__file__).resolve().parents[2])


def python_command(module: str, function: str, *args: str) -> list[str]:
    """The command line of a Python process that runs ``module.function()`` and exits with
    its return value, ``args`` in its ``sys.argv[1:]``. It finds this process's ``cimp``
    even where ``cimp`` is not installed (a source tree on ``PYTHONPATH``, or the current
    folder): the folder holding the package is appended to its ``sys.path``, after
    everything else, so that it shadows nothing."""
    code = (
        f"import sys; sys.path.append({ROOT!r}); "
        f"from {module} import {function} as main; raise SystemExit(main())"
    )
    return [sys.executable, "-c", code, *args]
