"""Named variants of the built-in plugins, with the PFACO paper's common settings
(Q = 2, rho = 0.2, alpha = 1, beta = 3) as the plugins' defaults."""

PFACO_SOURCE = "Liu et al., Pheromone-Focused ACO for path planning (arXiv 2601.07597)"
AS_SOURCE = "Dorigo, Maniezzo, Colorni 1996, IEEE SMC-B 26(1)"

_TRANSITION = ["edge-heuristic", "random-proportional"]

VARIANTS = [
    dict(
        name="as",
        plugins=["uniform-init", *_TRANSITION, "evaporation", "all-ants", "inverse-length"],
        description="Ant System: uniform tau0, every ant deposits Q/L",
        source=AS_SOURCE,
    ),
    dict(
        name="pfaco",
        plugins=["adpi", *_TRANSITION, "ltos", "psprs", "evaporation"],
        description="PFACO: ADPI + PSPRS + LTOS",
        source=PFACO_SOURCE,
    ),
    dict(
        name="pfaco-no-adpi",
        plugins=["uniform-init", *_TRANSITION, "ltos", "psprs", "evaporation"],
        description="PFACO ablation: uniform initial pheromone instead of ADPI",
        source=PFACO_SOURCE,
    ),
    dict(
        name="pfaco-no-psprs",
        plugins=["adpi", *_TRANSITION, "ltos", "all-ants", "evaporation"],
        description="PFACO ablation: every ant deposits instead of PSPRS",
        source=PFACO_SOURCE,
    ),
    dict(
        name="pfaco-no-ltos",
        plugins=["adpi", *_TRANSITION, "psprs", "evaporation", "inverse-length"],
        description="PFACO ablation: no re-parenting, deposit Q/L instead of Q/(L+Turn)",
        source=PFACO_SOURCE,
    ),
]
