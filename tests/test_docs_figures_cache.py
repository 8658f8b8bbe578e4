"""The docs build's figure cache (docs/hooks/figures.py): its key changes with every input the
figures are drawn from, and a hit draws nothing."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

HOOK = Path(__file__).resolve().parents[1] / "docs" / "hooks" / "figures.py"


@pytest.fixture
def hook(tmp_path, monkeypatch):
    """The hook module, pointed at a small copy of the inputs it hashes."""
    spec = importlib.util.spec_from_file_location("figures_hook_under_test", HOOK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    files = {
        "src/acokit/solve.py": "x = 1\n",
        "src/acokit/experiments/data.txt": "10x10\n",
        "plugins/acokit_plugins/adpi.py": "y = 2\n",
        "examples/acokit-example-plugin/src/acokit_example/corridor.py": "z = 3\n",
        "docs/hooks/figures.py": HOOK.read_text(),
        "docs/hooks/comparing.py": HOOK.with_name("comparing.py").read_text(),
        "examples/maps/instance1.map": "type octile\n",
        "tests/data/rosmaps/tb3_sandbox.yaml": "image: tb3_sandbox.pgm\n",
        "tests/data/rosmaps/tb3_sandbox.pgm": "P5\n",
        "benchmarks/results/racing.md": "| shape |\n",
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    ros = tmp_path / "tests/data/rosmaps/tb3_sandbox.yaml"
    monkeypatch.setattr(module, "ROOT", tmp_path)
    monkeypatch.setattr(module, "__file__", str(tmp_path / "docs/hooks/figures.py"))
    monkeypatch.setattr(module, "DATA", (tmp_path / "examples/maps/instance1.map", ros,
                                         ros.with_suffix(".pgm"),
                                         tmp_path / "benchmarks/results/racing.md"))  # fmt: skip
    return module


INPUTS = ["src/acokit/solve.py", "src/acokit/experiments/data.txt",
          "plugins/acokit_plugins/adpi.py", "docs/hooks/figures.py", "docs/hooks/comparing.py",
          "examples/acokit-example-plugin/src/acokit_example/corridor.py",
          "examples/maps/instance1.map",
          "tests/data/rosmaps/tb3_sandbox.yaml", "tests/data/rosmaps/tb3_sandbox.pgm",
          "benchmarks/results/racing.md"]  # fmt: skip


@pytest.mark.parametrize("name", INPUTS)
def test_the_key_changes_with_every_input_file(hook, tmp_path, name):
    before = hook.inputs_key()
    assert hook.inputs_key() == before
    with open(tmp_path / name, "a") as f:
        f.write("#")
    assert hook.inputs_key() != before


def test_the_key_changes_with_a_new_module_but_not_with_bytecode(hook, tmp_path):
    before = hook.inputs_key()
    cache = tmp_path / "src/acokit/__pycache__"
    cache.mkdir()
    (cache / "solve.cpython-311.pyc").write_bytes(b"\0")
    assert hook.inputs_key() == before
    (tmp_path / "src/acokit/new.py").write_text("")
    assert hook.inputs_key() != before


def test_the_key_changes_with_dpi_libraries_and_installed_plugins(hook, monkeypatch):
    before = hook.inputs_key()
    with monkeypatch.context() as m:
        m.setattr(hook, "DPI", hook.DPI + 1)
        assert hook.inputs_key() != before
    real = hook.metadata.version
    for library in hook.LIBRARIES:
        with monkeypatch.context() as m:
            m.setattr(hook.metadata, "version",
                      lambda n, lib=library: "0.0" if n == lib else real(n))  # fmt: skip
            assert hook.inputs_key() != before, library


def test_an_installed_plugin_package_changes_the_key(hook, monkeypatch):
    from importlib.metadata import EntryPoint

    before = hook.inputs_key()
    installed = list(hook.metadata.entry_points(group="acokit"))
    extra = EntryPoint("someone-else", "their_package", "acokit")
    monkeypatch.setattr(hook.metadata, "entry_points", lambda group: [*installed, extra])
    assert hook.inputs_key() != before


def _fake_figures(names, calls):
    def draw():
        calls.append(names)
        out = {}
        for name in names:
            fig = Figure(figsize=(1, 1))
            fig.text(0.5, 0.5, name)
            out[name] = fig
        return out

    return draw


def _fake_drawing(hook, monkeypatch) -> list:
    calls: list = []
    monkeypatch.setattr(hook, "draw", _fake_figures(hook.FIGURE_NAMES, calls))
    monkeypatch.setattr(hook, "draw_solving", _fake_figures(hook.SOLVING_FIGURE_NAMES, calls))
    comparing = _fake_figures(hook.COMPARING_FIGURE_NAMES, calls)
    monkeypatch.setattr(hook, "draw_comparing", lambda: (comparing(), {"runs": str(len(calls))}))
    monkeypatch.setattr(hook, "draw_results", _fake_figures(hook.RESULTS_FIGURE_NAMES, calls))
    return calls


ALL = 4  # draw, draw_solving, draw_comparing, draw_results: one call each per drawing
NAMES = ("FIGURE_NAMES", "SOLVING_FIGURE_NAMES", "COMPARING_FIGURE_NAMES", "RESULTS_FIGURE_NAMES")


def test_a_hit_draws_nothing_and_a_changed_input_draws_anew(hook, tmp_path, monkeypatch):
    calls = _fake_drawing(hook, monkeypatch)
    cache = tmp_path / "cache"
    first, numbers = hook.figure_pngs(cache)
    assert len(calls) == ALL and numbers == {"runs": "1"}
    assert set(first) == {name for names in NAMES for name in getattr(hook, names)}
    assert all(png[:4] == b"\x89PNG" for png in first.values())
    assert hook.figure_pngs(cache) == (first, numbers) and len(calls) == ALL  # nothing drawn
    (tmp_path / "src/acokit/solve.py").write_text("x = 2\n")
    assert hook.figure_pngs(cache)[1] == {"runs": str(ALL + 1)} and len(calls) == 2 * ALL
    assert [p.name for p in cache.iterdir()] == [hook.inputs_key()]  # the old entry is gone
    for damaged in ("tour.png", "comparing.json"):  # an incomplete entry is made again
        (cache / hook.inputs_key() / damaged).unlink()
        before = len(calls)
        hook.figure_pngs(cache)
        assert len(calls) == before + ALL and (cache / hook.inputs_key() / damaged).is_file()


def test_an_unwritable_cache_still_gives_the_figures(hook, tmp_path, monkeypatch, caplog):
    _fake_drawing(hook, monkeypatch)
    blocked = tmp_path / "file"
    blocked.write_text("")
    pngs, numbers = hook.figure_pngs(blocked / "cache")  # a file in the way: mkdir fails
    assert len(pngs) == sum(len(getattr(hook, names)) for names in NAMES)
    assert numbers and "cache not written" in caplog.text


def test_a_quoted_number_the_run_does_not_compute_fails_the_build(hook, monkeypatch):
    from types import SimpleNamespace

    page = SimpleNamespace(file=SimpleNamespace(src_uri="comparing.md"))
    monkeypatch.setattr(hook, "QUOTED", {"runs": "800"})
    assert hook.on_page_markdown("{{ c.runs }} runs", page, None, None) == "800 runs"
    with pytest.raises(KeyError, match="c.nope"):
        hook.on_page_markdown("{{ c.nope }}", page, None, None)
