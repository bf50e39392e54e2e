"""Command line: ``python -m replication reproduce [--out DIR] [--no-renders] [--seeds N]
[--ungated] [--scheduler URL]``; ``python -m replication instruct ...`` (see :func:`add_instruct`).
"""

import argparse
import math
import sys

from replication.huang.controls import ControlsFailed
from replication.huang.reproduce import reproduce
from replication.huang.scenarios import GENERATION_SEEDS
from replication.pipeline.output import RESULTS_DIR, check_data_option, check_out_option
from replication.pipeline.parallel import check_scheduler_option
from robot.demonstrations import load_manifest


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m replication")
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("reproduce", help="regenerate Tables I-IV and Figures 6, 7, 9, 10")
    run.add_argument("--out", default=RESULTS_DIR, help=f"output directory (default {RESULTS_DIR})")
    run.add_argument("--no-renders", action="store_true", help="skip the MuJoCo renders")
    run.add_argument("--seeds", type=int, default=len(GENERATION_SEEDS),
                     help=f"generation seeds 0..N-1 (default {len(GENERATION_SEEDS)})")
    run.add_argument("--ungated", action="store_true",
                     help="compute the tables even if the positive controls fail in the tables' "
                          "scene (gate.txt then says so); default: refuse, naming them")
    run.add_argument("--scheduler", metavar="URL",
                     help="run the sweeps on the Dask scheduler at URL (e.g. tcp://host:8786; "
                          "default: env MIMESIS_SCHEDULER, else both local cores)")
    instruct = add_instruct(commands)
    args = parser.parse_args(argv)
    if args.command == "instruct":
        return instruct_command(args, instruct)
    if args.seeds < 1:
        parser.error(f"--seeds must be at least 1; got {args.seeds}")
    out = check_out_option(parser, args.out)  # all checked before any computing
    check_scheduler_option(parser, args.scheduler)
    check_data_option(parser, load_manifest)
    try:
        written = reproduce(out, renders=not args.no_renders, progress=sys.stderr.isatty(),
                            seeds=tuple(range(args.seeds)), ungated=args.ungated)
    except ControlsFailed as error:
        raise SystemExit(f"error: {error}") from None
    for path in written:
        print(path)


def add_instruct(commands):
    """Add the ``instruct`` subcommand (one instruction applied to a mixture, or ``--write``)
    to ``commands``; return its parser."""
    from mimesis.effect import REGRESSORS
    from replication.beyond.instructions import EFFECT_MODELS

    instruct = commands.add_parser(
        "instruct", help="apply an instruction in words to a mixture ('go higher', ...), or "
                         "--write the closed-loop sessions and the four-way grids",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="example (too few height training mixtures lift a box for a confirmed effect "
               "model;\nthe forward-kinematics one sizes the step):\n"
               '  python -m replication instruct "not high enough, go higher to grasp" '
               "--effect-model fk")
    instruct.add_argument("text", nargs="?", help="the instruction, in quotes (see the example)")
    instruct.add_argument("--scenario", choices=("size", "height"), default="height")
    instruct.add_argument("--from", dest="start", nargs=2, type=float, metavar=("C1", "C2"),
                          help="the mixture to start from (default: the second primitive)")
    instruct.add_argument("--regressor", choices=REGRESSORS, default="linear")
    instruct.add_argument("--effect-model", choices=EFFECT_MODELS, default="confirmed",
                          help="learn the steps from the MuJoCo-confirmed effects (the "
                               "paper's) or from the forward-kinematics estimates")
    instruct.add_argument("--write", action="store_true",
                          help="run both sessions and the four-way grids in MuJoCo and write "
                               "instructions.csv and four_way.csv")
    instruct.add_argument("--out", default=RESULTS_DIR, help="output directory for --write")
    return instruct


def instruct_command(args, parser):
    """Run ``instruct``: a bad argument is a usage error of ``parser`` (exit 2) before any
    computing; an instruction refused or without an effect model exits 1, saying why."""
    from replication.beyond.instructions import NoEffectModelError, instruct_once, write_results

    if args.write:
        out = check_out_option(parser, args.out)  # all checked before any computing
        check_scheduler_option(parser)
        check_data_option(parser, load_manifest)
        for path in write_results(out):
            print(path)
        return 0
    if not args.text:
        parser.error("give an instruction in quotes, or --write")
    if args.start is not None and not all(map(math.isfinite, args.start)):
        parser.error(f"--from needs two finite coefficients; got {args.start}")
    check_scheduler_option(parser)
    try:
        print(instruct_once(args.text, args.scenario, args.start, args.regressor,
                            args.effect_model))
    except NoEffectModelError as error:
        raise SystemExit(f"error: {error} (try --effect-model fk)") from None
    except ValueError as error:  # a refused instruction (InstructionError) or a bad --from
        raise SystemExit(f"error: {error}") from None
    return 0


if __name__ == "__main__":
    main()
