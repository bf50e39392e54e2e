"""``python -m replication.inamura [--out DIR]``: write data/results/inamura/."""

import argparse

from replication.inamura.results import RESULTS_DIR, write


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m replication.inamura",
                                     description="Inamura et al.: Table 1 and Fig. 8 results")
    parser.add_argument("--out", default=str(RESULTS_DIR), help="output directory")
    args = parser.parse_args(argv)
    for path in write(args.out):
        print(path)


if __name__ == "__main__":
    main()
