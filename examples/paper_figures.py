"""Draw the PFACO paper's figures on Instance 1 with acokit, in one go.

    python examples/paper_figures.py --out figures/            # Fig. 2, 3, 4 as PNG
    python examples/paper_figures.py --out figures/ --format pdf --repetitions 10

Fig. 2: paths and final pheromone of the paper's six algorithms (those installed);
Fig. 3: best and mean length per iteration over repetitions; Fig. 4: the initial pheromone of
every initialisation strategy, normalised to [0, 1]. Each run's progress goes to stderr
unless --quiet. The same figures come from ``acokit plot pheromone|convergence|init``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import acokit
from acokit import plotting

HERE = Path(__file__).resolve().parent
INSTANCE1 = HERE / "maps" / "instance1.map"
START, GOAL = (0, 0), (9, 9)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("figures"), help="output folder")
    parser.add_argument("--format", choices=plotting.FORMATS, default="png")
    parser.add_argument("--map", type=Path, default=INSTANCE1, help="map (default Instance 1)")
    parser.add_argument("--ants", type=int, default=30)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--repetitions", type=int, default=10, help="runs per variant, Fig. 3")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--variant", action="append", dest="variants", metavar="NAME",
                        help="variants of Fig. 2 and 3 (repeatable; default: the paper's six)")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)

    def say(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr)

    known = acokit.catalogue().variants
    variants = args.variants or [v for v in plotting.PAPER_VARIANTS if v in known]
    grid = acokit.read_map(args.map)
    runs = plotting.run_variants(grid, START, GOAL, variants, args.ants, args.iterations,
                                 args.seed, args.repetitions, progress=say)  # fmt: skip
    first = {name: results[0] for name, results in runs.items()}
    figures = {
        "fig2-pheromone": plotting.pheromone_figure(grid, START, GOAL, first),
        "fig3-convergence": plotting.convergence_figure(runs),
        "fig4-initial-pheromone": plotting.initial_pheromone_figure(grid, START, GOAL),
    }
    for name, fig in figures.items():
        say(f"wrote {plotting.save(fig, args.out / f'{name}.{args.format}')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
