"""Compiled code that is what the user wrote: a composed kernel is reused only while nothing it
executes has changed, composition is safe from many threads and processes, a read-only cache
still runs, and whatever goes wrong in a step reaches the user as one line.

The freshness tests run real processes on a persistent cache folder and edit real files
between them, as a researcher editing a plugin (or acokit itself) would."""

from __future__ import annotations

import importlib
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from numba import njit

import acokit
from acokit import codecache
from acokit.construction import Steps, WalkPart
from acokit.grid import Grid, GridProblem
from acokit.testing import TRAP_MAP

ROOT = Path(__file__).resolve().parents[1]

# A construction rule whose weight calls a helper in a second module of its package.
RULE = """
import attrs
from numba import njit

import acokit
from acokit.construction import PROPORTIONAL
from bias_rule.helpers import bias


@njit(inline="always")
def biased_weight(ctx, P, A, k, node, prev, s):
    return ctx.table[node, s] * ctx.turn[prev, s] * bias(s)


@attrs.define(kw_only=True)
class Bias(acokit.Rule):
    name = "bias"
    steps = PROPORTIONAL.replace(weight=biased_weight)
    summary = "AS with a per-slot bias from a helper module"
"""
HELPER = """
from numba import njit


@njit(inline="always")
def bias(s):
    return 1.0
"""
# Solve with it; print the route, and whether the kernel came from numba's disk cache.
SOLVE = """
import json, sys
sys.path.insert(0, sys.argv[1])
import acokit
from acokit.construction import compose
from acokit.grid import GridProblem, read_map
registry = acokit.catalogue().copy()
variant = registry.get_variant("as")
if sys.argv[2] == "bias":
    from bias_rule import Bias
    registry.plugin(Bias)
    variant = variant.with_plugin("bias")
problem = GridProblem(read_map("examples/maps/grid20.map"), (0, 0), (19, 19))
r = acokit.run(problem, variant, 6, 3, seed=1, registry=registry)
k = next(iter(compose._KERNELS.values()))
print(json.dumps({"route": [int(v) for v in r.route], "length": r.length,
                  "hits": sum(k.stats.cache_hits.values()),
                  "misses": sum(k.stats.cache_misses.values())}))
"""


def _solve(cache: Path, pythonpath: Path, which: str = "bias") -> dict:
    env = {**os.environ, "ACOKIT_CACHE_DIR": str(cache), "PYTHONPATH": str(pythonpath)}
    out = subprocess.run([sys.executable, "-c", SOLVE, str(pythonpath), which], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=600)  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def warm(tmp_path_factory) -> Path:
    """A cache folder holding acokit's own compiled code (no composed kernel): each test's
    copy of it compiles only the compositions it makes, not all of acokit again."""
    folder = tmp_path_factory.mktemp("warm")
    _solve(folder, ROOT, "as")
    shutil.rmtree(folder / "kernels")
    return folder


def _fresh(warm: Path, at: Path) -> Path:
    """A cache with no composed kernel (acokit's own compiled code copied from ``warm``)."""
    shutil.copytree(warm, at)
    return at


def _package(folder: Path) -> Path:
    (folder / "bias_rule").mkdir(parents=True)
    (folder / "bias_rule" / "__init__.py").write_text(RULE)
    (folder / "bias_rule" / "helpers.py").write_text(HELPER)
    return folder / "bias_rule" / "helpers.py"


def test_editing_a_helper_in_another_module_compiles_the_kernel_anew(tmp_path, warm):
    helper = _package(tmp_path / "pkg")
    cache = _fresh(warm, tmp_path / "cache")
    first = _solve(cache, tmp_path / "pkg")
    again = _solve(cache, tmp_path / "pkg")
    assert (again["hits"], again["misses"]) == (1, 0)  # the cache works at all

    # A comment and a docstring cannot change the code: the compiled kernel is reused.
    helper.write_text(HELPER.replace("def bias(s):", 'def bias(s):\n    """Docs."""  # why'))
    cosmetic = _solve(cache, tmp_path / "pkg")
    assert (cosmetic["hits"], cosmetic["misses"]) == (1, 0)
    assert cosmetic["route"] == first["route"]

    # A change of what the helper computes: compiled anew, and equal to a fresh cache's run.
    helper.write_text(HELPER.replace("return 1.0", "return 1.0 + 50.0 * (s == 2)"))
    edited = _solve(cache, tmp_path / "pkg")
    assert edited["misses"] == 1 and edited["route"] != first["route"]
    assert _solve(_fresh(warm, tmp_path / "fresh"), tmp_path / "pkg")["route"] == edited["route"]


def test_editing_acokits_own_sampling_compiles_anew(tmp_path):
    """An edit to acokit.sampling.roulette in a scratch copy of acokit (on PYTHONPATH, ahead
    of the installed one) changes the next run, on the same cache, to a fresh cache's."""
    scratch = tmp_path / "scratch"
    shutil.copytree(ROOT / "src" / "acokit", scratch / "acokit",
                    ignore=shutil.ignore_patterns("__pycache__", "data"))  # fmt: skip
    (scratch / "acokit" / "data").symlink_to(ROOT / "src" / "acokit" / "data")
    shutil.copytree(ROOT / "plugins" / "acokit_plugins", scratch / "acokit_plugins",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    sampling = scratch / "acokit" / "sampling.py"
    cache = tmp_path / "cache"
    before = _solve(cache, scratch, "as")
    text = sampling.read_text()
    assert "    r = draw(rng) * total\n" in text
    sampling.write_text(text.replace("    r = draw(rng) * total\n",
                                     "    r = (1.0 - draw(rng)) * total\n"))  # fmt: skip
    after = _solve(cache, scratch, "as")
    assert after["misses"] == 1 and after["route"] != before["route"]
    assert _solve(tmp_path / "fresh", scratch, "as")["route"] == after["route"]


# --- the key covers what numba freezes ------------------------------------------------------


def _module(tmp_path: Path, name: str, text: str):
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(text))
    sys.path.insert(0, str(tmp_path))
    try:
        sys.modules.pop(name, None)
        importlib.invalidate_caches()
        return importlib.import_module(name)
    finally:
        sys.path.remove(str(tmp_path))


@pytest.mark.parametrize(
    ("before", "after", "changes"),
    [
        ("SCALE = 2.0", "SCALE = 3.0", True),  # a frozen global value
        ("SCALE = 2.0", "SCALE = 2.0  # a comment", False),
        ("TABLE = np.array([1.0, 2.0])", "TABLE = np.array([1.0, 2.5])", True),  # array bytes
        ("def helper(x):\n    return x", "def helper(x):\n    return -x", True),
        ("def helper(x):\n    return x", 'def helper(x):\n    """Doc."""\n    return x', False),
    ],
)
def test_the_digest_follows_globals_helpers_and_values(tmp_path, before, after, changes):
    body = textwrap.dedent("""
        import numpy as np
        SCALE = 2.0
        TABLE = np.array([1.0, 2.0])
        def helper(x):
            return x
        def step(x):
            return helper(x) * SCALE * TABLE[0]
        """)
    assert before in body
    first = _module(tmp_path, "digest_a", body)
    (tmp_path / "b").mkdir()
    second = _module(tmp_path / "b", "digest_a", body.replace(before, after))
    assert (codecache.code_digest([first.step]) != codecache.code_digest([second.step])) is changes


def test_the_digest_follows_closures_and_other_modules(tmp_path):
    lib = _module(tmp_path, "digest_lib", "def f(x):\n    return x + 1\n")
    (tmp_path / "edited").mkdir()
    edited = _module(tmp_path / "edited", "digest_lib", "def f(x):\n    return x + 2\n")

    def make(module, value):
        def step(x):
            return module.f(x) + value

        return step

    digest = codecache.code_digest
    assert digest([make(lib, 1)]) == digest([make(lib, 1)])
    assert digest([make(lib, 1)]) != digest([make(lib, 2)])  # a closure's value
    assert digest([make(lib, 1)]) != digest([make(edited, 1)])  # a helper in another module


def test_acokits_own_compiled_code_is_cached_under_the_cache_folder_not_its_sources():
    from acokit.kernels import _deposit_sparse

    cache = _deposit_sparse._cache
    assert isinstance(cache._impl.locator, codecache.OwnCodeLocator)
    assert Path(cache.cache_path).is_relative_to(codecache.root())
    assert cache._impl.locator.get_source_stamp() == codecache.package_stamp()


# --- safety: threads, processes, a read-only cache ------------------------------------------

THREADS = """
import sys, threading
from acokit.construction import PROPORTIONAL, compose
from acokit.grid import walk
errors = []
def compose_many(i):
    for j in range(20):
        try:  # 20 compositions, each composed by all 6 threads at once
            compose.kernel(walk, [PROPORTIONAL], [("alpha", "kill", f"x{j}")])
        except Exception as exc:
            errors.append(repr(exc))
threads = [threading.Thread(target=compose_many, args=(i,)) for i in range(6)]
for t in threads: t.start()
for t in threads: t.join()
print(len(errors), len(compose._KERNELS), errors[:3])
"""


def test_composition_is_safe_from_many_threads(tmp_path):
    env = {**os.environ, "ACOKIT_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", THREADS], cwd=ROOT, env=env, timeout=300,
                         capture_output=True, text=True)  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.split()[:2] == ["0", "20"], out.stdout
    assert len(list((tmp_path / "kernels").glob("acokit_walk_*.py"))) == 20


def test_processes_composing_at_once_on_one_cache_agree(tmp_path, warm):
    pkg = tmp_path / "pkg"
    _package(pkg)
    cache = _fresh(warm, tmp_path / "cache")
    env = {**os.environ, "ACOKIT_CACHE_DIR": str(cache), "PYTHONPATH": str(pkg)}
    procs = [subprocess.Popen([sys.executable, "-c", SOLVE, str(pkg), "bias"], cwd=ROOT, env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for _ in range(3)]  # fmt: skip
    results = []
    for p in procs:
        out, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-2000:]
        results.append(json.loads(out.splitlines()[-1])["route"])
    assert results[0] == results[1] == results[2]
    assert _solve(cache, pkg)["route"] == results[0]


def test_an_unwritable_cache_folder_still_runs_with_one_warning(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")  # below a file no folder can be made, even by root
    env = {**os.environ, "ACOKIT_CACHE_DIR": str(blocker / "cache")}
    out = subprocess.run(
        [sys.executable, "-m", "acokit", "solve", "examples/maps/grid20.map", "--start", "0,0",
         "--goal", "19,19", "--variant", "as", "--iterations", "3", "--json"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    warnings = [line for line in out.stderr.splitlines() if "warning" in line]  # no progress
    assert len(warnings) == 1 and warnings[0].startswith("acokit: warning: cache folder")
    assert "private temporary folder" in warnings[0]
    assert json.loads(out.stdout)["success"]


def test_a_cache_folder_others_may_write_is_refused(tmp_path):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    assert codecache._unusable(shared) == "is writable by other users"
    assert codecache._unusable(tmp_path / "new") is None
    assert (tmp_path / "new").stat().st_mode & 0o777 == 0o700


# --- one error path -------------------------------------------------------------------------

PROBLEM = GridProblem(Grid.from_ascii(TRAP_MAP), (0, 0), (11, 9))


def _with_steps(steps: Steps, params: dict | None = None, python: bool = False):
    import attrs

    steps = attrs.evolve(steps, python=python)

    @attrs.define(kw_only=True)
    class Extra(acokit.Plugin):
        name = "test-extra"
        summary = "walk steps under test"

        @acokit.hookimpl
        def acokit_walk_steps(self, colony):
            return WalkPart(self.name, steps, params or {})

    registry = acokit.catalogue().copy()
    registry.plugin(Extra)
    return registry, registry.get_variant("as").with_plugin("test-extra")


@njit(inline="always")
def _count_moves(ctx, P, A, k, node, slot, target):
    A[k].moves += 1.0


def test_a_walk_steps_plugin_with_no_parameters_simply_works():
    registry, variant = _with_steps(Steps(moved=_count_moves, ant_fields=("moves",)))
    r = acokit.run(PROBLEM, variant, 4, 2, seed=0, registry=registry)
    assert r.success


def _raise_in_moved(ctx, P, A, k, node, slot, target):
    if node >= 0:
        raise ValueError("the moved step refuses")


@pytest.mark.parametrize("python", [False, True], ids=["compiled", "plain-python"])
def test_an_exception_in_a_step_is_one_line_with_the_plugin_file_and_line(python):
    registry, variant = _with_steps(Steps(moved=_raise_in_moved), python=python)
    with pytest.raises(acokit.PluginError) as info:
        acokit.run(PROBLEM, variant, 4, 1, seed=0, registry=registry)
    message = str(info.value)
    line = _raise_in_moved.__code__.co_firstlineno + 2
    assert "\n" not in message
    assert message.startswith("plugin 'test-extra' walk step _raise_in_moved (")
    assert f"test_kernel_cache.py:{line})" in message
    assert message.endswith("raised ValueError: the moved step refuses")
    assert isinstance(info.value.__cause__, ValueError)  # kept for --debug


def _untypable(ctx, P, A, k, node, slot, target):
    ctx.tau[node, 0] = "not a number"


def test_a_step_that_does_not_compile_is_one_line_without_colour_codes():
    registry, variant = _with_steps(Steps(moved=_untypable))
    with pytest.raises(acokit.PluginError) as info:
        acokit.run(PROBLEM, variant, 4, 1, seed=0, registry=registry)
    message = str(info.value)
    assert "\x1b" not in message and "\n" not in message
    line = _untypable.__code__.co_firstlineno + 1
    assert message.startswith(f"plugin 'test-extra' walk step (tests/test_kernel_cache.py:{line}")
    assert "does not compile: No implementation of function" in message and "setitem" in message


def test_debug_shows_the_whole_traceback(monkeypatch, capsys):
    from cli_runner import run_cli

    code, _, err = run_cli(monkeypatch, capsys, "--debug", "solve", "examples/maps/grid20.map",
                           "--start", "0,0", "--goal", "19,19", "--variant", "no-such")  # fmt: skip
    assert code == 2
    assert "Traceback (most recent call last)" in err
    assert err.strip().splitlines()[-1].startswith("acokit: error: unknown variant 'no-such'")
    code, _, err = run_cli(monkeypatch, capsys, "solve", "examples/maps/grid20.map",
                           "--start", "0,0", "--goal", "19,19", "--variant", "no-such")  # fmt: skip
    assert code == 2 and "Traceback" not in err and len(err.strip().splitlines()) == 1


# --- acokit cache ---------------------------------------------------------------------------


def test_acokit_cache_lists_shows_prunes_and_clears(tmp_path, warm):
    tmp_path = _fresh(warm, tmp_path / "cache")
    env = {**os.environ, "ACOKIT_CACHE_DIR": str(tmp_path)}
    solve = [sys.executable, "-m", "acokit", "solve", "examples/maps/grid20.map", "--start",
             "0,0", "--goal", "19,19", "--variant", "pfaco", "--iterations", "2"]  # fmt: skip
    assert (
        subprocess.run(solve, cwd=ROOT, env=env, capture_output=True, timeout=600).returncode == 0
    )
    listing = subprocess.run(
        [sys.executable, "-m", "acokit", "cache", "list", "--json"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    rows = json.loads(listing.stdout)["kernels"]
    assert len(rows) == 1 and rows[0]["plugins"] == ["random-proportional", "ltos"]
    assert rows[0]["bytes"] > 0 and any(f.endswith(".nbi") for f in rows[0]["files"])
    key = rows[0]["key"]
    shown = subprocess.run([sys.executable, "-m", "acokit", "cache", "show", key[:8]], cwd=ROOT,
                           env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert "acokit_plugins.ltos" in shown.stdout and "def entry(" in shown.stdout
    bad = subprocess.run([sys.executable, "-m", "acokit", "cache", "show", "zzzz"], cwd=ROOT,
                         env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert bad.returncode == 2 and "no composed kernel match key 'zzzz'" in bad.stderr
    kept = subprocess.run(
        [sys.executable, "-m", "acokit", "cache", "prune", "--days", "1"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert "removed 0 composed kernel(s)" in kept.stdout
    note = tmp_path / "kernels" / f"{rows[0]['name']}.json"
    os.utime(note, (0, 0))  # unused since 1970
    pruned = subprocess.run(
        [sys.executable, "-m", "acokit", "cache", "prune", "--days", "1"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert "removed 1 composed kernel(s)" in pruned.stdout
    assert not list((tmp_path / "kernels").glob("acokit_walk_*"))
    cleared = subprocess.run([sys.executable, "-m", "acokit", "cache", "clear"], cwd=ROOT,
                             env=env, capture_output=True, text=True, timeout=120)  # fmt: skip
    assert cleared.returncode == 0 and not (tmp_path / "numba").exists()
