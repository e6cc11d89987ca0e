"""Write (or --check) workflow/schemas/config.schema.yaml from solver.config.PARAMETERS.

    python workflow/scripts/make_schema.py           # regenerate the committed schema
    python workflow/scripts/make_schema.py --check   # exit 1 when it is out of date
"""

import argparse
import sys
from pathlib import Path

from solver.study import schema_yaml

SCHEMA = Path(__file__).resolve().parents[1] / "schemas" / "config.schema.yaml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare, do not write")
    ap.add_argument("--output", type=Path, default=SCHEMA)
    args = ap.parse_args(argv)
    text = schema_yaml()
    if args.check:
        current = args.output.read_text() if args.output.exists() else ""
        if current != text:
            print(f"{args.output} is out of date: run python workflow/scripts/make_schema.py",
                  file=sys.stderr)
            return 1
        return 0
    args.output.write_text(text)
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
