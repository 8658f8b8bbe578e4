"""The PFACO paper's baselines and the classic ACO family as named plugin compositions.

Naming convention:

* ``NAME`` (``eas``, ``asrank``, ``mmas``, ``acs``, ``bwas``, ``ihmaco``, ``ncaaco``) is the
  **paper preset**: the PFACO paper's common settings Q = 2, rho = 0.2, alpha = 1, beta = 3
  (section IV-B), and every other parameter as the algorithm's own source fixes it;
* ``NAME-classic`` is the algorithm's **own published defaults** (ACOTSP's for the TSP
  family, RPS's for IHMACO). Budgets (ants, iterations) are not part of a variant: the
  sources' m = n (cities) has no grid meaning; IHMACO's are m = 50, NC = 30.

Heuristic: ``edge-heuristic`` (eta = 1/d_ij, the PFACO paper's eq. 4, also the classic TSP
form) except IHMACO and NCAACO, grid algorithms using the goal distance. Sources and open
questions: ``reference/ACO_VARIANTS.md``.
"""

ACOTSP = "ACOTSP 1.03 defaults (Stuetzle)"
PAPER = "PFACO paper common settings Q=2, rho=0.2, alpha=1, beta=3"
CLASSIC = "own published defaults"

EAS_SOURCE = "Dorigo, Maniezzo & Colorni 1996, IEEE SMC-B 26(1); ACOTSP eas_update"
RAS_SOURCE = "Bullnheimer, Hartl & Strauss 1999, CEJOR 7(1); ACOTSP ras_update"
MMAS_SOURCE = "Stuetzle & Hoos 2000, FGCS 16(8); ACOTSP mmas_update"
ACS_SOURCE = "Dorigo & Gambardella 1997, IEEE TEC 1(1); ACOTSP"
BWAS_SOURCE = "Cordon, Fernandez de Viana & Herrera 2002; ACOTSP bwas_update"
IHMACO_SOURCE = (
    "Liu et al. 2023, Knowledge-Based Systems 271:110540; formulas code-derived from "
    "robot-path-simulation rps/aco/ihmaco.py (paper unread)"
)
NCAACO_SOURCE = (
    "Luo et al. 2020, Neural Computing and Applications (unread): composition after the "
    "recalled mechanism list, every rule a guess"
)


def _as_family(init, selection, *, rho, beta, Q):
    """Init, eta = 1/d_ij, AS transition, evaporation, ``selection``, deposit Q/L."""
    return [
        init,
        "edge-heuristic",
        ("random-proportional", {"beta": beta}),
        ("evaporation", {"rho": rho}),
        selection,
        ("inverse-length", {"Q": Q}),
    ]


def _estimate_init(form, *, rho, Q):
    return ("length-estimate-init", {"Q": Q, "rho": rho, "form": form})


def _mmas(*, rho, beta, Q):
    return [
        *_as_family(_estimate_init("rho", rho=rho, Q=Q), "mmas-deposit", rho=rho, beta=beta, Q=Q),
        ("mmas-bounds", {"Q": Q, "rho": rho}),
    ]


def _acs(*, rho, beta, Q):
    return [
        _estimate_init("n", rho=rho, Q=Q),
        "edge-heuristic",
        ("pseudo-random-proportional", {"beta": beta, "q0": 0.9, "xi": 0.1}),
        ("acs-global-update", {"rho": rho}),
        ("inverse-length", {"Q": Q}),
    ]


def _bwas(*, rho, beta, Q):
    init = _estimate_init("n", rho=rho, Q=Q)
    return _as_family(init, ("best-worst", {"rho": rho}), rho=rho, beta=beta, Q=Q)


def _ihmaco(*, beta, Q):
    return [
        ("ihmaco-init", {"tau0": 1.0}),
        "goal-heuristic",
        ("ihmaco-transition", {"beta": beta}),
        ("ihmaco-direction", {}),
        ("ihmaco-turn", {"T0": 1.0}),
        ("ihmaco-evaporation", {"rho": 0.2}),
        "all-ants",
        ("ihmaco-fitness", {"Q": Q, "w1": 0.5, "w2": 1.0}),
    ]


#: NCAACO-approx. Unknown (the paper could not be read): every formula and constant. What
#: is recalled, unverified, is only its mechanism list: unequal initial pheromone, a
#: pseudo-random rule whose q0 adapts with the iteration, a best-and-worst global update,
#: a "dynamic punishment" against deadlock. Each is filled by a labelled stand-in:
#: ncaaco-init (sharpened MAACO ratio), adaptive-q0 (linear 0.2 -> 0.8), best-worst with
#: BWAS's restart and mutation off, kill + dead-end-penalty. Results are not NCAACO's.
NCAACO = [
    "ncaaco-init",
    "goal-heuristic",
    ("adaptive-q0", {"beta": 3.0, "dead_end": "kill"}),
    ("evaporation", {"rho": 0.2}),
    ("best-worst", {"rho": 0.2, "restart_distance": 0.0, "mutation_rate": 0.0}),
    ("inverse-length", {"Q": 2.0}),
    "dead-end-penalty",
]

_PAPER_SETTINGS = {"rho": 0.2, "beta": 3.0, "Q": 2.0}


def _pair(name, build, title, source, classic, classic_note=""):
    """The paper preset ``name`` and ``name-classic``; ``build(classic, rho, beta, Q)``."""
    return [
        {
            "name": name,
            "plugins": build(False, **_PAPER_SETTINGS),
            "description": f"{title}; paper preset ({PAPER})",
            "source": source,
        },
        {
            "name": f"{name}-classic",
            "plugins": build(True, **classic),
            "description": f"{title}; {CLASSIC}{classic_note}",
            "source": source,
        },
    ]


def _ranked_family(selection):
    """EAS/ASrank: uniform tau0 = 1 like the paper's ``as``; classic: ACOTSP's Q/(rho L_hat)."""

    def build(classic, *, rho, beta, Q):
        init = _estimate_init("rho", rho=rho, Q=Q) if classic else "uniform-init"
        return _as_family(init, selection, rho=rho, beta=beta, Q=Q)

    return build


def _generic(builder):
    return lambda classic, **settings: builder(**settings)


VARIANTS = [
    {
        "name": "as-classic",
        "plugins": _as_family(
            _estimate_init("rho", rho=0.5, Q=1.0), "all-ants", rho=0.5, beta=2.0, Q=1.0
        ),
        "description": f"Ant System; {CLASSIC} ({ACOTSP}: rho=0.5, beta=2, Q=1, tau0=1/(rho L_hat))",
        "source": "Dorigo, Maniezzo & Colorni 1996, IEEE SMC-B 26(1); ACOTSP",
    },
    *_pair(
        "eas",
        _ranked_family("elitist"),
        "Elitist AS: every ant + e=M copies of the best-so-far deposit Q/L",
        EAS_SOURCE,
        {"rho": 0.5, "beta": 2.0, "Q": 1.0},
        classic_note=f" ({ACOTSP}: rho=0.5, beta=2, Q=1; e=n cities read as e=M)",
    ),
    *_pair(
        "asrank",
        _ranked_family("rank-based"),
        "Rank-based AS: best w-1=5 ants weighted w-r, best-so-far weighted w=6",
        RAS_SOURCE,
        {"rho": 0.1, "beta": 2.0, "Q": 1.0},
        classic_note=f" ({ACOTSP}: rho=0.1, beta=2, Q=1, w=6)",
    ),
    *_pair(
        "mmas",
        _generic(_mmas),
        "MAX-MIN AS: iteration-best (restart-best every 25th) deposits, tau in "
        "[tau_min, tau_max], tau0 = tau_max estimate, restarts",
        MMAS_SOURCE,
        {"rho": 0.02, "beta": 2.0, "Q": 1.0},
        classic_note=f" ({ACOTSP}: rho=0.02, beta=2, Q=1, p_best=0.05)",
    ),
    *_pair(
        "acs",
        _generic(_acs),
        "Ant Colony System: q0=0.9 rule, local update xi=0.1 towards tau0=Q/(n L_hat), "
        "best-so-far global update",
        ACS_SOURCE,
        {"rho": 0.1, "beta": 2.0, "Q": 1.0},
        classic_note=f" ({ACOTSP}: rho=0.1, beta=2, Q=1)",
    ),
    *_pair(
        "bwas",
        _generic(_bwas),
        "Best-Worst AS (Cordon et al.): best-so-far deposits, worst ant penalised, "
        "mutation, restart",
        BWAS_SOURCE,
        {"rho": 0.1, "beta": 2.0, "Q": 1.0},
        classic_note=f" ({ACOTSP}: rho=0.1, beta=2, Q=1, mutation 0.3)",
    ),
    {
        "name": "ihmaco",
        "plugins": _ihmaco(beta=3.0, Q=2.0),
        "description": (
            "IHMACO (code-derived from RPS): directional init, direction+turn factors, "
            f"q0(t) schedule, growing rho(t), Q/(w1 L + w2 Turns); paper preset ({PAPER})"
        ),
        "source": IHMACO_SOURCE,
    },
    {
        "name": "ihmaco-classic",
        "plugins": _ihmaco(beta=7.0, Q=2.5),
        "description": (
            "IHMACO (code-derived from RPS); own defaults beta=7, Q=2.5 "
            "(run with --ants 50 --iterations 30 for its m and NC)"
        ),
        "source": IHMACO_SOURCE,
    },
    {
        "name": "ncaaco",
        "plugins": NCAACO,
        "description": (
            "NCAACO-approx: guessed composition (focused init, linear q0, best-worst update, "
            "kill + dead-end penalty); NOT the published algorithm; paper common settings"
        ),
        "source": NCAACO_SOURCE,
        "approximation": True,
    },
]
