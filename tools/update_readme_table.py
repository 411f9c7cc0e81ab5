"""Maintainers: put the comparison table of a study into the README, as ``markdown_comparison`` writes it.

    amputee-gait reproduce --out out && python tools/update_readme_table.py out/comparison.json

The README's table of results is the one under "## The study on the shipped
defaults" (from its ``| walk |`` header to the first blank line); nothing else
changes. Run it after shipping new gains or prostheses, and commit the README.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from amputee_gait.walking.comparison import TABLE_HEADER, markdown_comparison

README = Path(__file__).resolve().parents[1] / "README.md"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("comparison", type=Path, help="comparison.json of `amputee-gait reproduce` or `compare`")
    args = parser.parse_args(argv)
    table = markdown_comparison(json.loads(args.comparison.read_text(encoding="utf-8")))
    text = README.read_text(encoding="utf-8")
    start = text.find("| " + " | ".join(TABLE_HEADER) + " |")
    if start < 0:
        print(f"error: {README} has no table with the header {TABLE_HEADER}", file=sys.stderr)
        return 2
    end = text.find("\n\n", start)
    README.write_text(text[:start] + table + text[end:], encoding="utf-8")
    print(f"updated the table in {README}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
