"""A broken or conflicting plugin package cannot take acokit down (issue 22): every command
that does not use it works, with one warning line naming the distribution and the error, and
a command that names one of its plugins or variants fails with that error in its one line.

The packages are real installed distributions, not mocks: a ``.dist-info`` folder (METADATA
and entry_points.txt, what pip writes) beside the module, in a folder that a subprocess finds
on its ``PYTHONPATH`` (or that a test puts on ``sys.path`` for an in-process catalogue).
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from acokit.catalogue import catalogue
from acokit.errors import ConfigError, PluginError

ROOT = Path(__file__).resolve().parents[1]
GRID20 = ROOT / "examples" / "maps" / "grid20.map"
# --quiet: no progress lines on stderr when numba compiles the kernels first
SOLVE = ["solve", str(GRID20), "--start", "0,0", "--goal", "19,19", "--iterations", "2",
         "--quiet"]  # fmt: skip

#: A plugin class a package can register: an initial pheromone of ones.
PLUGIN = """
import attrs
import numpy as np

import acokit


@attrs.define(kw_only=True)
class {cls}(acokit.Plugin):
    name = "{name}"
    claims = frozenset({{"initial_pheromone"}})
    summary = "ones everywhere (a test package)"

    @acokit.hookimpl
    def acokit_initial_pheromone(self, colony):
        p = colony.problem
        return np.ones((p.n_nodes, p.n_slots))
"""

PFACO = '["{init}", "edge-heuristic", "random-proportional", "ltos", "psprs", "evaporation"]'

#: What each test package's module holds, by distribution name; each also registers a
#: variant ``<module>-variant`` built on its plugin ``<module>-init``, unless it fails first.
MODULES = {
    "acokit-missing-import": "import acokit_no_such_module  # noqa: F401\n",
    "acokit-register-raises": PLUGIN.format(cls="Init", name="register-raises-init")
    + """

@acokit.hookimpl
def acokit_register(registry):
    registry.plugin(Init)  # registered, then the hook fails: none of it may be merged
    raise RuntimeError("boom in acokit_register")
""",
    "acokit-exits-on-import": "import sys\n\nsys.exit(0)\n",
    "acokit-exits-in-register": PLUGIN.format(cls="Init", name="exits-in-register-init")
    + """

@acokit.hookimpl
def acokit_register(registry):
    registry.plugin(Init)
    raise SystemExit(0)
""",
    # "aaa": sorts before "acokit", yet the built-ins load first and keep their names
    "aaa-takes-adpi": PLUGIN.format(cls="Adpi", name="adpi")
    + PLUGIN.format(cls="Init", name="takes-adpi-init")
    + f"""

@acokit.hookimpl
def acokit_register(registry):
    registry.plugin(Init)
    registry.plugin(Adpi)
    registry.variant("takes-adpi-variant", plugins={PFACO.format(init="takes-adpi-init")})
""",
    "acokit-good": PLUGIN.format(cls="Init", name="good-init")
    + f"""

@acokit.hookimpl
def acokit_register(registry):
    registry.plugin(Init)
    registry.variant("good-variant", plugins={PFACO.format(init="good-init")})
""",
}

#: The error each package's warning line and note carry.
ERRORS = {
    "acokit-missing-import": "ModuleNotFoundError: No module named 'acokit_no_such_module'",
    "acokit-register-raises": "RuntimeError: boom in acokit_register",
    "acokit-exits-on-import": "SystemExit: 0",
    "acokit-exits-in-register": "SystemExit: 0",
    "aaa-takes-adpi": "plugin name 'adpi' is already registered by acokit 0.1.0",
}


def module_name(dist: str) -> str:
    return dist.replace("-", "_")


def install(site: Path, dist: str) -> None:
    """``dist`` 1.0 installed in ``site`` as pip would: its module and its dist-info (the
    RECORD lets ``acokit plugins`` name the distribution as a plugin's origin)."""
    module = module_name(dist)
    (site / f"{module}.py").write_text(textwrap.dedent(MODULES[dist]))
    info = site / f"{module}-1.0.dist-info"
    info.mkdir(parents=True)
    files = {"METADATA": f"Metadata-Version: 2.1\nName: {dist}\nVersion: 1.0\n",
             "entry_points.txt": f"[acokit]\n{module.split('_', 1)[1]} = {module}\n"}  # fmt: skip
    for name, text in files.items():
        (info / name).write_text(text)
    record = [f"{module}.py,,", *(f"{info.name}/{name},," for name in [*files, "RECORD"])]
    (info / "RECORD").write_text("\n".join(record) + "\n")


def run(site: Path, *args: str) -> subprocess.CompletedProcess:
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(filter(None, [str(site), os.environ.get("PYTHONPATH")])),
    }
    return subprocess.run([sys.executable, "-m", "acokit", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=120)  # fmt: skip


def warning_line(dist: str) -> str:
    module = module_name(dist)
    return (f"acokit: warning: package {dist} 1.0 (entry point '{module.split('_', 1)[1]} = "
            f"{module}') failed to load; its plugins are left out: {ERRORS[dist]}")  # fmt: skip


@pytest.fixture
def site(tmp_path) -> Path:
    path = tmp_path / "site"
    path.mkdir()
    return path


@pytest.mark.parametrize("dist", [d for d in MODULES if d != "acokit-exits-in-register"
                                  and d != "acokit-good"])  # fmt: skip
def test_a_broken_package_leaves_other_commands_working(site, dist):
    install(site, dist)
    done = run(site, *SOLVE)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("pfaco: (0, 0) -> (19, 19): length"), done.stdout
    assert done.stderr.splitlines() == [warning_line(dist)]


@pytest.mark.parametrize(("dist", "how"), [("acokit-missing-import", "toml"),
                                           ("acokit-register-raises", "variant"),
                                           ("acokit-exits-on-import", "variant"),
                                           ("aaa-takes-adpi", "variant"),
                                           ("aaa-takes-adpi", "toml")])  # fmt: skip
def test_a_command_naming_its_plugins_fails_with_its_error(site, tmp_path, dist, how):
    install(site, dist)
    prefix = module_name(dist).split("_", 1)[1].replace("_", "-")
    if how == "toml":
        spec = tmp_path / "mine.toml"
        spec.write_text(f'base = "pfaco"\nadd = ["{prefix}-init"]\n')
        done = run(site, *SOLVE, "--variant", str(spec))
        unknown = f"acokit: error: unknown plugin '{prefix}-init'; installed plugins: "
    else:
        done = run(site, *SOLVE, "--variant", f"{prefix}-variant")
        unknown = f"acokit: error: unknown variant '{prefix}-variant'; known variants: "
    assert done.returncode == 2, done.stdout + done.stderr
    assert done.stdout == ""
    warning, error = done.stderr.splitlines()  # no traceback: two lines
    assert warning == warning_line(dist)
    assert error.startswith(unknown), error
    assert error.endswith(f" (package {dist} 1.0 failed to load: {ERRORS[dist]})"), error


def test_acokit_plugins_lists_the_refused_packages_with_their_errors(site):
    for dist in MODULES:
        install(site, dist)
    done = run(site, "plugins")
    assert done.returncode == 0, done.stderr
    refused = sorted(d for d in MODULES if d != "acokit-good")
    # built-ins first, then by distribution: the warnings come in that order
    assert done.stderr.splitlines() == [warning_line(d) for d in refused]
    listed = done.stdout.split("\nnot loaded (their plugins and variants are left out):\n")
    assert len(listed) == 2, done.stdout
    plugins, packages = listed
    assert "good-init" in plugins and "acokit-good 1.0" in plugins
    assert "takes-adpi-init" not in plugins  # refused whole, not half-merged
    rows = packages.splitlines()
    assert [row.split()[0] for row in rows] == refused
    for dist, row in zip(refused, rows, strict=True):
        assert row.startswith(f"  {dist} 1.0 ") and row.endswith(f": {ERRORS[dist]}"), row
    # the good package still works beside four broken ones
    done = run(site, *SOLVE, "--variant", "good-variant")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("good-variant: (0, 0) -> (19, 19): length"), done.stdout


@pytest.fixture
def fresh(site, monkeypatch, capsys):
    """A catalogue loaded afresh in this process with ``site`` on ``sys.path`` (the cached
    one stays as it was), and the lines it printed on stderr."""

    def load(*dists: str):
        for dist in dists:
            install(site, dist)
        monkeypatch.syspath_prepend(str(site))
        registry = catalogue.__wrapped__()
        return registry, capsys.readouterr().err.splitlines()

    yield load
    for dist in MODULES:
        sys.modules.pop(module_name(dist), None)


def test_system_exit_in_register_is_refused_like_any_error(fresh):
    registry, err = fresh("acokit-exits-in-register", "acokit-good")
    assert err == [warning_line("acokit-exits-in-register")]
    assert "exits-in-register-init" not in registry.plugins
    assert "good-init" in registry.plugins and "good-variant" in registry.variants
    assert registry.get_variant("good-variant").registry is registry
    [refusal] = registry.refused
    assert (refusal.package, refusal.error) == ("acokit-exits-in-register 1.0", "SystemExit: 0")


def test_a_refused_package_is_merged_not_at_all(fresh):
    registry, _ = fresh("aaa-takes-adpi", "acokit-register-raises")
    reference = catalogue()
    assert registry.plugins["adpi"] == reference.plugins["adpi"]  # the built-in kept its name
    assert set(registry.plugins) == set(reference.plugins)
    assert set(registry.variants) == set(reference.variants)


def test_a_conflict_note_goes_only_with_its_own_names(fresh):
    registry, _ = fresh("aaa-takes-adpi", "acokit-missing-import")
    conflict = "(package aaa-takes-adpi 1.0 failed to load"
    missing = "(package acokit-missing-import 1.0 failed to load"
    with pytest.raises(PluginError) as own:
        registry.plugin_class("takes-adpi-init")
    assert conflict in str(own.value) and missing in str(own.value)
    with pytest.raises(ConfigError) as other:  # not one of its names; the import's may be
        registry.get_variant("no-such-variant")
    assert conflict not in str(other.value) and missing in str(other.value)


def test_the_refusals_survive_copy_and_pickle(fresh):
    import pickle

    registry, _ = fresh("acokit-missing-import")
    assert registry.copy().refused == registry.refused
    assert pickle.loads(pickle.dumps(registry)).refused == registry.refused
