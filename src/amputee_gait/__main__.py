"""``python -m amputee_gait``: the ``amputee-gait`` command, with the process settings of its entry point.

For a machine where the console script is not on PATH (a cluster's batch job, a venv not activated):
one BLAS thread, and SIGTERM ending the command through its ``with`` blocks (a job's worker pool shut
down), as :mod:`.entry_point` sets them before NumPy loads.
"""

import sys

from .entry_point import main

sys.exit(main())
