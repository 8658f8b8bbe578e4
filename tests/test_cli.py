"""The command line: the exact `acokit solve` form, listings, and one-line errors for bad input."""

import json
import subprocess
import sys

import pytest
from cli_runner import run_cli

MAP = "....\n.@@.\n....\n"


@pytest.fixture
def map_file(tmp_path):
    path = tmp_path / "small.map"
    path.write_text(f"type octile\nheight 3\nwidth 4\nmap\n{MAP}")
    return path


def test_solve_json_has_the_promised_fields(monkeypatch, capsys, map_file):
    code, out, _ = run_cli(
        monkeypatch, capsys, "solve", map_file, "--start", "0,0", "--goal", "3,2",
        "--variant", "pfaco", "--ants", "5", "--iterations", "3", "--seed", "1", "--json",
    )  # fmt: skip
    assert code == 0
    data = json.loads(out)
    assert data["success"] is True
    assert data["path"][0] == [0, 0] and data["path"][-1] == [3, 2]
    for key in ("length", "turns", "time_s", "optimum", "gap"):
        assert key in data
    assert data["length"] >= data["optimum"]


def test_solve_prints_a_summary(monkeypatch, capsys, map_file):
    code, out, _ = run_cli(
        monkeypatch, capsys, "solve", map_file, "--start", "0,0", "--goal", "3,2"
    )
    assert code == 0 and "length" in out and "optimum" in out


def test_unreachable_goal_is_reported_not_raised(monkeypatch, capsys, tmp_path):
    path = tmp_path / "split.map"
    path.write_text(".@.\n.@.\n")
    code, out, _ = run_cli(
        monkeypatch, capsys, "solve", path, "--start", "0,0", "--goal", "2,1", "--json"
    )
    assert code == 1  # grep's convention: nothing found is 1, an error 2
    data = json.loads(out)
    assert data["success"] is False and "unreachable" in data["reason"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--start", "9,0", "--goal", "3,2"], "start (9, 0) is outside"),
        (["--start", "1,1", "--goal", "3,2"], "start (1, 1) is on an obstacle"),
        (["--start", "0,0", "--goal", "3,-1"], "goal (3, -1) is outside"),
        (["--start", "a,b", "--goal", "3,2"], "must be X,Y"),
        (["--start", "0,0", "--goal", "3,2", "--variant", "nope"], "known variants: "),
        (
            ["--start", "0,0", "--goal", "3,2", "--param", "rho=1.5"],
            "'rho' of plugin 'evaporation' must be in (0, 1): 1.5",
        ),
        (["--start", "0,0", "--goal", "3,2", "--param", "rho=nan"], "must be finite"),
        (
            ["--start", "0,0", "--goal", "3,2", "--param", "bogus=1"],
            "no plugin of variant 'pfaco' takes parameter 'bogus'",
        ),
        (
            ["--start", "0,0", "--goal", "3,2", "--ants", "0"],
            "'ants' must be a whole number >= 1: 0",
        ),
        (["--start", "0,0", "--goal", "3,2", "--iterations", "-2"], "'iterations' must be"),
        (["--start", "0,0", "--goal", "3,2", "--time-limit", "-1"], "'time_limit' must be > 0"),
    ],
)
def test_bad_input_gets_one_line_and_nonzero_exit(monkeypatch, capsys, map_file, args, message):
    code, out, err = run_cli(monkeypatch, capsys, "solve", map_file, *args)
    assert code != 0
    assert message in err
    assert err.count("\n") == 1 and "Traceback" not in err


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", "has 2 cells, expected 3"),
        ("type octile\nheight 1\nwidth 3\nmap\n.?.\n", "unknown character '?'"),
        ("type octile\nheight two\nwidth 3\nmap\n...\n", "whole numbers"),
        ("type octile\nheight 0\nwidth 0\nmap\n", "size must be"),
        ("type octile\nheight 999999\nwidth 3\nmap\n", "size must be"),
    ],
)
def test_malformed_map_files(monkeypatch, capsys, tmp_path, content, message):
    path = tmp_path / "bad.map"
    path.write_text(content)
    code, _, err = run_cli(monkeypatch, capsys, "solve", path, "--start", "0,0", "--goal", "1,0")
    assert code == 2 and message in err and err.count("\n") == 1


def test_missing_map(monkeypatch, capsys, tmp_path):
    code, _, err = run_cli(
        monkeypatch, capsys, "solve", tmp_path / "x.map", "--start", "0,0", "--goal", "1,0"
    )
    assert code == 2 and "map file not found" in err


def test_conflicting_plugins_in_a_toml_variant(monkeypatch, capsys, map_file, tmp_path):
    spec = tmp_path / "two-inits.toml"
    spec.write_text('base = "pfaco"\nadd = []\n[params]\n')
    bad = tmp_path / "bad.toml"
    bad.write_text(
        'plugins = ["adpi", "uniform-init", "edge-heuristic", "random-proportional",'
        ' "psprs", "evaporation", "ltos"]\n'
    )
    code, _, err = run_cli(
        monkeypatch, capsys, "solve", map_file, "--start", "0,0", "--goal", "3,2", "--variant", bad
    )
    assert code == 2
    assert "plugins 'adpi' and 'uniform-init' both claim role 'initial_pheromone'" in err
    code, out, _ = run_cli(
        monkeypatch, capsys, "solve", map_file, "--start", "0,0", "--goal", "3,2", "--variant", spec
    )
    assert code == 0


def test_unknown_plugin_in_a_toml_variant_lists_installed(monkeypatch, capsys, map_file, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "pfaco"\nadd = ["no-such-plugin"]\n')
    code, _, err = run_cli(
        monkeypatch, capsys, "solve", map_file, "--start", "0,0", "--goal", "3,2", "--variant", bad
    )
    assert (
        code == 2 and "unknown plugin 'no-such-plugin'; installed plugins:" in err and "adpi" in err
    )


def test_variants_and_plugins_listings(monkeypatch, capsys):
    code, out, _ = run_cli(monkeypatch, capsys, "variants")
    assert code == 0
    for name in ("as", "pfaco", "pfaco-no-adpi", "pfaco-no-psprs", "pfaco-no-ltos"):
        assert any(line.split()[0] == name for line in out.splitlines())
    code, out, _ = run_cli(monkeypatch, capsys, "plugins")
    assert code == 0 and "adpi" in out and "acokit 0.1.0" in out


def test_installed_entry_point_runs(tmp_path, map_file):
    proc = subprocess.run(
        [sys.executable, "-m", "acokit", "solve", str(map_file), "--start", "0,0", "--goal", "3,2", "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["success"] is True
