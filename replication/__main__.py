"""Command line: ``python -m replication reproduce [--out DIR] [--no-renders] [--seeds N]``."""

import argparse

from replication.experiments import GENERATION_SEEDS
from replication.reproduce import RESULTS_DIR, reproduce


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m replication")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("reproduce", help="regenerate Tables I-IV and Figures 6, 7, 9, 10")
    run.add_argument("--out", default=RESULTS_DIR, help=f"output directory (default {RESULTS_DIR})")
    run.add_argument("--no-renders", action="store_true", help="skip the MuJoCo renders")
    run.add_argument("--seeds", type=int, default=len(GENERATION_SEEDS),
                     help=f"generation seeds 0..N-1 (default {len(GENERATION_SEEDS)})")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error(f"--seeds must be at least 1; got {args.seeds}")
    for path in reproduce(args.out, renders=not args.no_renders, seeds=tuple(range(args.seeds))):
        print(path)


if __name__ == "__main__":
    main()
