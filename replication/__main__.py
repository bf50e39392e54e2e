"""Command line: ``python -m replication reproduce [--out DIR] [--no-renders]``."""

import argparse

from replication.reproduce import RESULTS_DIR, reproduce


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m replication")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("reproduce", help="regenerate Tables I-IV and Figures 6, 7, 9, 10")
    run.add_argument("--out", default=RESULTS_DIR, help=f"output directory (default {RESULTS_DIR})")
    run.add_argument("--no-renders", action="store_true", help="skip the MuJoCo renders")
    args = parser.parse_args(argv)
    for path in reproduce(args.out, renders=not args.no_renders):
        print(path)


if __name__ == "__main__":
    main()
