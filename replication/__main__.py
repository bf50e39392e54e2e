"""Command line: ``python -m replication reproduce [--out DIR] [--no-renders] [--seeds N]
[--scheduler URL]``.
"""

import argparse
import sys

from replication.compute import connect, use_scheduler
from replication.experiments import GENERATION_SEEDS
from replication.reproduce import RESULTS_DIR, check_out_dir, reproduce


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m replication")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("reproduce", help="regenerate Tables I-IV and Figures 6, 7, 9, 10")
    run.add_argument("--out", default=RESULTS_DIR, help=f"output directory (default {RESULTS_DIR})")
    run.add_argument("--no-renders", action="store_true", help="skip the MuJoCo renders")
    run.add_argument("--seeds", type=int, default=len(GENERATION_SEEDS),
                     help=f"generation seeds 0..N-1 (default {len(GENERATION_SEEDS)})")
    run.add_argument("--scheduler", metavar="URL",
                     help="run the sweeps on the Dask scheduler at URL (e.g. tcp://host:8786; "
                          "default: env MIMESIS_SCHEDULER, else both local cores)")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error(f"--seeds must be at least 1; got {args.seeds}")
    try:  # both checked before any computing
        out = check_out_dir(args.out)
    except ValueError as error:
        parser.error(f"--out: {error}")
    try:
        if args.scheduler:
            use_scheduler(args.scheduler)
        connect()
    except (ConnectionError, ValueError) as error:
        parser.error(f"--scheduler: {error}")
    for path in reproduce(out, renders=not args.no_renders, progress=sys.stderr.isatty(),
                          seeds=tuple(range(args.seeds))):
        print(path)


if __name__ == "__main__":
    main()
