"""Draw the PFACO paper's Fig. 2, 3 and 4 with acokit on the reconstruction of Instance 1.

    python examples/paper_figures.py --out figures/            # Fig. 2, 3, 4 as PNG
    python examples/paper_figures.py --out figures/ --format pdf --repetitions 10

The numbers are the paper's (pfaco.tex). Fig. 2: paths (top) and final pheromone (bottom) of
its six algorithms (those installed), two columns wide. Fig. 3: the initial pheromone of its
six initialisation strategies, (a) constant ... (f) ADPI, normalised to [0, 1], one column
wide; strategies acokit reconstructs are marked (approx.). Fig. 4: best-so-far and mean
length per iteration over repetitions, with the optimum, one column wide.

``examples/maps/instance1.map`` is a reconstruction of the paper's Instance 1 from its text
(10x10, start (0, 0), goal (9, 9)): its optimum is 16.83, where the paper's A* gives 19.657
on the original map, so lengths are not comparable with the paper's. Each run's progress goes
to stderr unless --quiet. The same figures come from ``acokit plot pheromone|init|convergence``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import acokit
from acokit import paper, recording
from acokit.figures import convergence, pheromone, style

HERE = Path(__file__).resolve().parent
INSTANCE1 = HERE / "maps" / "instance1.map"
START, GOAL = (0, 0), (9, 9)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("figures"), help="output folder")
    parser.add_argument("--format", choices=style.FORMATS, default="png")
    parser.add_argument("--map", type=Path, default=INSTANCE1,
                        help="map (default: the reconstruction of Instance 1)")  # fmt: skip
    parser.add_argument("--ants", type=int, default=30)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--repetitions", type=int, default=10, help="runs per variant, Fig. 4")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--variant",
        action="append",
        dest="variants",
        metavar="NAME",
        help="variants of Fig. 2 and 4 (repeatable; default: the paper's six)",
    )
    parser.add_argument("--colorbar", choices=("each", "shared"), default="each",
                        help="Fig. 2: a colour bar per panel, or one shared scale")  # fmt: skip
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)

    def say(line: str) -> None:
        if not args.quiet:
            print(line, file=sys.stderr)

    known = acokit.catalogue().variants
    variants = args.variants or [v for v in paper.PAPER_VARIANTS if v in known]
    grid = acokit.read_map(args.map)
    where = ("Instance 1 (reconstruction)" if args.map.resolve() == INSTANCE1
             else args.map.name)  # fmt: skip
    budget = f"{args.ants} ants, {args.iterations} iterations"
    runs = recording.run_variants(grid, START, GOAL, variants, args.ants, args.iterations,
                                 args.seed, args.repetitions, progress=say)  # fmt: skip
    first = {name: results[0] for name, results in runs.items()}
    figures = {
        "fig2-pheromone": pheromone.pheromone_figure(
            grid, START, GOAL, first, colorbar=args.colorbar,
            title=f"Paths and final pheromone on {where}, {budget}"),
        "fig3-initial-pheromone": pheromone.initial_pheromone_figure(
            grid, START, GOAL, title=f"Initial pheromone on {where}"),
        "fig4-convergence": convergence.convergence_figure(
            runs, title=f"Path length per iteration on {where}, {budget}"),
    }  # fmt: skip
    args.out.mkdir(parents=True, exist_ok=True)  # save writes into an existing folder only
    for name, fig in figures.items():
        say(f"wrote {style.save(fig, args.out / f'{name}.{args.format}')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
