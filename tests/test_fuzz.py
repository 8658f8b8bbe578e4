"""Fuzzing the file readers: whatever the bytes, a reader returns a valid parse or raises one
clean AcokitError; never another exception, never a hang (a deadline per example).

Inputs are raw bytes, valid files with random edits (so that parsing gets deep), and, for the
TOML readers, documents built from the readers' own keys with values of any TOML type.
"""

import json
import math
import os
import tempfile
import tomllib
from datetime import timedelta
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import acokit
from acokit.cli.plot import read_runs
from acokit.errors import AcokitError
from acokit.experiments import ExperimentSpec
from acokit.experiments.spec import SPEC_KEYS
from acokit.grid import Grid, GridProblem, read_map, read_scenarios
from acokit.hooks import assemble
from acokit.tsp import TSPProblem
from acokit.tsp.solve import known_optimum
from acokit.tsp.tsplib import read_tour, read_tsp
from acokit.tune.spec import TuneSpec
from acokit.variant import Variant

#: Examples per reader: 150 in the suite; ACOKIT_FUZZ_EXAMPLES=5000 for a deeper search.
FUZZ = settings(max_examples=int(os.environ.get("ACOKIT_FUZZ_EXAMPLES", 150)),
                deadline=timedelta(seconds=5), database=None,
                suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
WORK = Path(tempfile.mkdtemp(prefix="acokit-fuzz-"))

MAP = b"type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n..T.\n"
ASCII_MAP = b"....\n.@@.\n....\n"
SCEN = b"version 1\n0\tm.map\t4\t3\t0\t0\t3\t2\t3.82842712\n1\tm.map\t4\t3\t0\t2\t3\t0\t3.8\n"
TSP = (b"NAME : five\nTYPE : TSP\nCOMMENT : fuzz seed\nDIMENSION : 5\nEDGE_WEIGHT_TYPE : EUC_2D\n"
       b"NODE_COORD_SECTION\n1 0 0\n2 10 0\n3 10 10\n4 0 10\n5 5 5\nEOF\n")  # fmt: skip
GEO = TSP.replace(b"EUC_2D", b"GEO").replace(b"10 10", b"38.24 20.42")
TOUR = b"NAME : five.opt.tour\nTYPE : TOUR\nDIMENSION : 5\nTOUR_SECTION\n1\n2\n5\n3\n4\n-1\nEOF\n"
VARIANT = (b'base = "pfaco"\nremove = ["ltos"]\nadd = [{ name = "ltos", depth = 2 }]\n'
           b"params = { rho = 0.3 }\n")  # fmt: skip
PLUGINS = (b'plugins = ["uniform-init", "edge-heuristic", "random-proportional", "evaporation",'
           b' "all-ants", "inverse-length"]\n')  # fmt: skip
SPEC = (b'name = "fuzz"\nvariants = ["as", { name = "p3", base = "pfaco", '
        b"params = { rho = 0.3 } }]\n"
        b'datasets = [{ name = "ten", path = "10x10", limit = 2 }]\nbudgets = ["5-3", [4, 2]]\n'
        b'repetitions = 2\nseed = 7\ntime_limit = 1.5\ncorner = "one-side"\n'
        b'layout = "metrics"\n')  # fmt: skip
ROS_YAML = (b"image: m.pgm\nresolution: 0.5\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
            b"occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n")  # fmt: skip
PGM = b"P5\n3 2\n255\n" + bytes([0, 254, 205, 89, 90, 255])
BEST = b"five : 40\nother : 7\n"
TUNE = (b'name = "fz"\nbase = "as"\ntrain = ["10x10"]\nbudget = "5-3"\ntrials = 2\n'
        b"train_repetitions = 1\n")  # fmt: skip
RUNS = b"variant,dataset,budget,instance,seed,length\nas,d,5-3,i0,0,10.5\nas,d,5-3,i1,1,11\n"
PROBE = GridProblem(Grid.from_ascii("....\n.@..\n...."), (0, 0), (3, 2))


@st.composite
def edited(draw, seed: bytes):
    """``seed`` with up to 8 random edits: a byte replaced, bytes inserted, a range deleted."""
    data = bytearray(seed)
    for _ in range(draw(st.integers(0, 2) | st.integers(0, 8))):  # mostly few edits
        at = draw(st.integers(0, len(data)))
        op = draw(st.sampled_from(("replace", "insert", "delete")))
        if op == "replace" and at < len(data):
            data[at] = draw(st.integers(0, 255) | st.sampled_from(b"0123456789 .-@\n"))
        elif op == "insert":
            data[at:at] = draw(
                st.binary(max_size=6)
                | st.sampled_from(
                    [
                        b"\n",
                        b"\t",
                        b"\xef\xbb\xbf",
                        b"-1",
                        b"1e300",
                        b"nan",
                        b"999999999",
                        b'"',
                        b"=",
                    ]
                )
            )
        else:
            del data[at : at + draw(st.integers(1, 12))]
    return bytes(data)


def any_bytes(*seeds: bytes):
    return st.binary(max_size=300) | st.one_of(*(edited(s) for s in seeds))


toml_scalars = (
    st.booleans()
    | st.integers(-(2**63), 2**63 - 1)
    | st.floats()
    | st.text(max_size=12)
    | st.sampled_from(["pfaco", "as", "10x10", "5-3", "ltos", "two-opt", "rho", "../x"])
    | st.sampled_from(
        ["a\x00b", "x" * 300, "/dev/null", ".", "x.toml", "\x00.toml", "x" * 300 + ".toml", "/"]
    )
)  # paths no system can open
KEYS = st.sampled_from(["name", "base", "path", "limit", "rho", "depth", "instances", "x"])
toml_values = st.recursive(toml_scalars, lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(KEYS, inner, max_size=4), max_leaves=12)  # fmt: skip


def toml(value) -> str:
    """A TOML value (inline form) of a Python one."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") \
            if math.isinf(value) else repr(value)  # fmt: skip
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(map(toml, value)) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {toml(v)}" for k, v in value.items()) + "}"


def documents(keys):
    return st.dictionaries(st.sampled_from(keys), toml_values, max_size=len(keys)).map(
        lambda d: "".join(f"{k} = {toml(v)}\n" for k, v in d.items()).encode()
    )


@st.composite
def one_value_changed(draw, seed: bytes):
    """The TOML document ``seed`` with one key's value (or one item of it) replaced by any
    TOML value: each validator meets every type in turn, the rest of the file being valid."""
    doc = tomllib.loads(seed.decode())
    key = draw(st.sampled_from(sorted(doc)))
    new = draw(toml_values)
    if isinstance(doc[key], list) and doc[key] and draw(st.booleans()):
        doc[key][draw(st.integers(0, len(doc[key]) - 1))] = new
    else:
        doc[key] = new
    return "".join(f"{k} = {toml(v)}\n" for k, v in doc.items()).encode()


def write(data: bytes, name: str) -> Path:
    path = WORK / name
    path.write_bytes(data)
    return path


def clean(read, data: bytes, name: str):
    """Run ``read`` on a file holding ``data``: its value, or None after an AcokitError."""
    try:
        value = read(write(data, name))
    except AcokitError as exc:
        assert "\n" not in str(exc).strip(), f"a multi-line error: {exc}"
        event(f"refused: {type(exc).__name__}")
        return None
    event("parsed")
    return value


@FUZZ
@given(any_bytes(MAP, ASCII_MAP))
def test_map_reader(data):
    grid = clean(read_map, data, "m.map")
    if grid is not None:
        assert grid.free.dtype == bool and grid.free.ndim == 2 and grid.free.size >= 1


@FUZZ
@given(any_bytes(SCEN))
def test_scenario_reader(data):
    scenarios = clean(read_scenarios, data, "s.scen")
    for s in scenarios or []:
        assert math.isfinite(s.optimal_length) and s.optimal_length >= 0


@FUZZ
@given(any_bytes(TSP, GEO))
def test_tsplib_reader_and_its_distances(data):
    def read(path):
        instance = read_tsp(path)
        return instance, instance.distances()

    out = clean(read, data, "t.tsp")
    if out is not None:
        instance, dist = out
        assert dist.shape == (instance.n, instance.n) and np.isfinite(dist).all()
        assert (dist == np.round(dist)).all() and (dist >= 0).all()


@FUZZ
@given(any_bytes(TOUR))
def test_tour_reader(data):
    tour = clean(lambda p: read_tour(p, 5), data, "t.opt.tour")
    if tour is not None:
        assert sorted(tour.tolist()) == list(range(5))


@FUZZ
@given(any_bytes(VARIANT, PLUGINS) | one_value_changed(VARIANT) | one_value_changed(PLUGINS)
       | documents(["name", "base", "plugins", "add", "remove",
                                                "params", "description", "other"]))  # fmt: skip
def test_variant_toml_reader(data):
    def read(path):
        variant = Variant.from_toml(path)
        assemble(variant, PROBE)  # every plugin and parameter checked, as a run would
        return variant

    variant = clean(read, data, "v.toml")
    assert variant is None or isinstance(variant, Variant)


@FUZZ
@given(any_bytes(SPEC) | one_value_changed(SPEC) | documents([*SPEC_KEYS, "other"]))
def test_experiment_spec_toml_reader(data):
    spec = clean(ExperimentSpec.from_toml, data, "spec.toml")
    assert spec is None or isinstance(spec, ExperimentSpec)


@FUZZ
@given(any_bytes(ROS_YAML), any_bytes(PGM))
def test_ros_yaml_map_and_its_image_reader(yaml_data, image):
    write(image, "m.pgm")
    grid = clean(read_map, yaml_data, "m.yaml")
    if grid is not None:
        assert grid.free.dtype == bool and grid.free.ndim == 2


@FUZZ
@given(any_bytes(PGM))
def test_plain_image_map_reader(data):
    grid = clean(read_map, data, "i.pgm")
    if grid is not None:
        assert grid.free.dtype == bool and grid.free.ndim == 2


@FUZZ
@given(any_bytes(BEST))
def test_best_solutions_reader(data):
    write(TSP, "five.tsp")
    found = clean(lambda p: known_optimum(TSPProblem(WORK / "five.tsp")), data, "bestSolutions.txt")
    if found is not None and found[0] is not None:
        assert math.isfinite(found[0]) and found[0] > 0


@FUZZ
@given(any_bytes(TUNE) | one_value_changed(TUNE))
def test_tune_spec_toml_reader(data):
    spec = clean(TuneSpec.from_toml, data, "tune.toml")
    assert spec is None or isinstance(spec, TuneSpec)


@FUZZ
@given(any_bytes(RUNS))
def test_runs_csv_reader(data):
    import pandas as pd

    try:
        frame = clean(read_runs, data, "runs.csv")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError):
        return  # pandas' own parse errors: the plot commands own their messages (issue 24, 8)
    assert frame is None or isinstance(frame, pd.DataFrame)


def test_the_fuzz_seeds_are_valid_files():
    """The edits start from files that parse, so the fuzzing reaches past the first line."""
    assert read_map(write(MAP, "seed.map")).free.shape == (3, 4)
    assert len(read_scenarios(write(SCEN, "seed.scen"))) == 2
    assert read_tsp(write(TSP, "seed.tsp")).n == 5 and read_tsp(write(GEO, "geo.tsp")).n == 5
    assert read_tour(write(TOUR, "seed.opt.tour"), 5).size == 5
    for seed in (VARIANT, PLUGINS):
        assemble(Variant.from_toml(write(seed, "seed.toml")), PROBE)
    assert ExperimentSpec.from_toml(write(SPEC, "seed-spec.toml")).repetitions == 2
    write(PGM, "m.pgm")
    assert read_map(write(ROS_YAML, "seed.yaml")).free.shape == (2, 3)
    assert read_map(write(PGM, "seed.pgm")).free.shape == (2, 3)
    write(TSP, "five.tsp")
    write(BEST, "bestSolutions.txt")
    assert known_optimum(TSPProblem(WORK / "five.tsp"))[0] == 40
    assert TuneSpec.from_toml(write(TUNE, "seed-tune.toml")).train_repetitions == 1
    assert len(read_runs(write(RUNS, "seed.csv"))) == 2
    with pytest.raises(AcokitError):
        read_map(write(b"\x00\x01", "junk.map"))
    assert acokit.AcokitError is AcokitError
