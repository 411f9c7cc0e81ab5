"""The ``amputee-gait`` command: the process settings that must precede NumPy's import, then the CLI."""

from __future__ import annotations

import os
import signal


def _exit_on_sigterm(signum, frame):
    raise SystemExit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    """Set one BLAS thread unless the user chose otherwise, then run :func:`amputee_gait.cli.main`."""
    # The walks' linear algebra is 9x9, where one thread is fastest; starting OpenBLAS's pool
    # of threads costs every command ~0.08 s (measured: `import numpy` 0.17 s, 0.10 s with one
    # thread), and a pool of worker processes would each start one per core.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    # SIGTERM (`kill`, a cluster's time limit) exits as Ctrl-C does, through the `with` blocks: a
    # job's worker pool is shut down (by default its processes were left running, orphaned) and
    # its log closed. The exit status is the shell's for the signal.
    signal.signal(signal.SIGTERM, _exit_on_sigterm)
    from .cli import main as run_command_line

    return run_command_line(argv)
