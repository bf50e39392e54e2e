"""The command line every Inamura command shares: its ``--out`` folder, checked first.

    python -m replication.inamura.generation_study [--out DIR]   # and the other studies
"""

from __future__ import annotations

import argparse
from pathlib import Path

from replication.pipeline.output import RESULTS_DIR as RESULTS_ROOT
from replication.pipeline.output import check_data_option, check_out_option
from replication.pipeline.parallel import check_scheduler_option
from robot.whole_body import load_manifest

#: Where the Inamura commands write by default: the committed set.
RESULTS_DIR = RESULTS_ROOT / "inamura"


def parse_out(argv, prog, description) -> Path:
    """The checked ``--out DIR`` (default :data:`RESULTS_DIR`) of a command line ``argv``.

    ``--help`` prints the usage; a folder results cannot be written to, or a
    ``MIMESIS_SCHEDULER`` that is malformed, unreachable or not Dask, is a usage error
    (exit 2) naming it, and missing or malformed whole-body data exit 1 naming the file
    and the command that regenerates them, before any computing (:func:`check_out_option`,
    :func:`~replication.pipeline.parallel.check_scheduler_option`).
    """
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("--out", default=RESULTS_DIR, metavar="DIR",
                        help=f"output directory (default {RESULTS_DIR})")
    out = check_out_option(parser, parser.parse_args(argv).out)
    check_scheduler_option(parser)
    check_data_option(parser, load_manifest)
    return out
