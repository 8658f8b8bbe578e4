"""Figures drawn from results, one module per purpose; each figure function returns a
`matplotlib.figure.Figure` built without pyplot, and `acokit.figures.style.save` writes it.

- `acokit.figures.style`: journal widths, fonts, colormaps, line styles, `save`;
- `acokit.figures.maps`: the map, the best path over one iteration's walks, a ROS map;
- `acokit.figures.pheromone`: final (Fig. 2) and initial (Fig. 3) pheromone on the map;
- `acokit.figures.convergence`: best-so-far per iteration (Fig. 4);
- `acokit.figures.ablation`: the PFACO components on and off;
- `acokit.figures.comparison`: critical-difference diagrams and anytime ECDFs;
- `acokit.figures.tour`: a TSP tour.

The runs they draw come from `acokit.recording` (runs made for a figure) or, as a DataFrame,
from `acokit.experiments.load_results`; the paper's names from `acokit.paper`.
"""
