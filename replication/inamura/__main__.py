"""``python -m replication.inamura [--out DIR]``: write data/results/inamura/."""

from replication.inamura import claims
from replication.inamura.command import parse_out
from replication.inamura.results import write


def main(argv=None):
    out = parse_out(argv, "python -m replication.inamura",
                    "Inamura et al.: Table 1 and Fig. 8 results")
    for path in write(out):
        print(path)
    print(claims.write(out))


if __name__ == "__main__":
    main()
