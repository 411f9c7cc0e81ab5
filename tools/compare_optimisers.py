"""Best cost reached against evaluations, for optimisation runs side by side (one panel per problem).

    python tools/compare_optimisers.py --panel normal DE=runs/normal CMA-ES=runs/normal_cmaes \\
        --panel hydraulic DE=runs/prosthesis_hydraulic CMA-ES=runs/prosthesis_hydraulic_cmaes \\
        --out docs/optimisers_de_vs_cmaes.png

Each run's ``evaluations.jsonl`` is read in the order the evaluations finished
(the order the search received them in, generation by generation); the curve is
the lowest cost logged so far. Prints each run's final best cost and evaluations.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def best_so_far(run_dir: Path) -> np.ndarray:
    lines = (Path(run_dir) / "evaluations.jsonl").read_text(encoding="utf-8").splitlines()
    return np.minimum.accumulate([json.loads(line)["cost"] for line in lines if line.strip()])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--panel", nargs="+", action="append", required=True, metavar="TITLE LABEL=RUN_DIR",
                        help="a panel's title, then one LABEL=RUN_DIR per run")
    parser.add_argument("--out", type=Path, required=True, help="figure file (.png)")
    args = parser.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(args.panel), figsize=(5.5 * len(args.panel), 4), squeeze=False)
    for ax, (title, *runs) in zip(axes[0], args.panel):
        for run in runs:
            label, folder = run.split("=", 1)
            curve = best_so_far(Path(folder))
            ax.plot(np.arange(1, len(curve) + 1), curve, label=f"{label} ({curve[-1]:.3f})")
            print(f"{title}  {label:8s} best cost {curve[-1]:.4f} after {len(curve)} evaluations ({folder})")
        ax.set_title(title)
        ax.set_xlabel("evaluations (walks)")
        ax.set_ylabel("best cost so far (deg)")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
