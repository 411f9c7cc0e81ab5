"""The ``amputee-gait`` command: the process settings that must precede NumPy's import, then the CLI."""

from __future__ import annotations

import os


def main(argv: list[str] | None = None) -> int:
    """Set one BLAS thread unless the user chose otherwise, then run :func:`amputee_gait.cli.main`."""
    # The walks' linear algebra is 9x9, where one thread is fastest; starting OpenBLAS's pool
    # of threads costs every command ~0.08 s (measured: `import numpy` 0.17 s, 0.10 s with one
    # thread), and a pool of worker processes would each start one per core.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    from .cli import main as run_command_line

    return run_command_line(argv)
