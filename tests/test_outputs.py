"""Every file acokit writes follows one rule (`acokit.outputs`, issue 24 cases 1, 2, 8, 9): it
never replaces what is not a regular file it may overwrite (device nodes, FIFOs, sockets,
folders), nor any of the command's inputs, a store or a spec; regular files are replaced
atomically, symlinks written through; an unwritable output is one line, before any long run."""

import contextlib
import hashlib
import os
import socket
import stat
import subprocess
from pathlib import Path

import pytest
from cli_runner import run_cli

from acokit.errors import AcokitError, ConfigError
from acokit.experiments import ExperimentSpec, run_experiment
from acokit.outputs import OutputError, check_output, write_output

pytestmark = pytest.mark.timeout(120)

LINE_MAP = "type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n"


def one_line_error(code, err, *needles):
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("acokit: error: "), err
    assert "Traceback" not in err
    for needle in needles:
        assert needle in err, err


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def leftovers(folder: Path) -> list[str]:
    return [p.name for p in folder.rglob("*") if p.name.endswith(".tmp")]


@pytest.fixture(scope="module")
def store(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("store") / "small.sqlite"
    spec = ExperimentSpec.create(name="small", variants=["as", "pfaco"], datasets=["10x10"],
                                 budgets=["5-3"], limit=3, seed=1)  # fmt: skip
    run_experiment(spec, store=path, workers=1)
    return path


def special(path: Path, kind: str) -> Path:
    """A non-regular file at `path`: a character device (a copy of the null device), a FIFO, a
    socket or a folder."""
    if kind == "device":
        os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    elif kind == "fifo":
        os.mkfifo(path)
    elif kind == "socket":
        sock = socket.socket(socket.AF_UNIX)
        sock.bind(str(path))
        sock.close()
    else:
        path.mkdir()
    return path


def same_kind(path: Path, kind: str) -> bool:
    mode = os.lstat(path).st_mode
    return {"device": stat.S_ISCHR, "fifo": stat.S_ISFIFO, "socket": stat.S_ISSOCK,
            "folder": stat.S_ISDIR}[kind](mode)  # fmt: skip


@contextlib.contextmanager
def immutable(folder: Path):
    """A folder nobody, root included, can create files in (chattr +i)."""
    if subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode:
        pytest.skip("chattr +i is not supported here")
    try:
        yield folder
    finally:
        subprocess.run(["chattr", "-i", str(folder)], check=True)


# ------------------------------------------------------- 1. experiment table / runs -o


@pytest.mark.timeout(30)  # a FIFO opened for writing would block: the timeout fails the test
@pytest.mark.parametrize("kind", ["device", "fifo", "socket", "folder"])
@pytest.mark.parametrize("command", ["table", "runs"])
def test_table_and_runs_never_replace_a_special_file(monkeypatch, capsys, store, tmp_path,
                                                     kind, command):  # fmt: skip
    target = special(tmp_path / "out.md", kind)
    code, _, err = run_cli(monkeypatch, capsys, "experiment", command, store, "-o", target)
    assert code == 2 and err.count("\n") == 1 and str(target) in err, err
    assert same_kind(target, kind) and leftovers(tmp_path) == []
    if kind == "device":
        assert os.lstat(target).st_rdev == os.makedev(1, 3)
    # through a symlink: the link and what it points to stay as they were
    link = tmp_path / "link.md"
    link.symlink_to(target)
    code, _, err = run_cli(monkeypatch, capsys, "experiment", command, store, "-o", link)
    assert code == 2 and err.count("\n") == 1, err
    assert link.is_symlink() and same_kind(target, kind)


def test_a_symlink_output_is_written_through(monkeypatch, capsys, store, tmp_path):
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    target.chmod(0o640)
    link = tmp_path / "link.csv"
    link.symlink_to(target.name)  # relative, as `ln -s real.csv link.csv` makes it
    code, out, err = run_cli(monkeypatch, capsys, "experiment", "runs", store, "-o", link)
    assert code == 0, err
    assert link.is_symlink() and os.readlink(link) == "real.csv"
    assert target.read_text().startswith("task,variant,") and target.stat().st_mode & 0o777 == 0o640
    # a dangling link is written through too: the file it names is created
    dangling = tmp_path / "dangling.md"
    dangling.symlink_to(tmp_path / "new.md")
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", store, "-o", dangling)
    assert code == 0 and dangling.is_symlink() and (tmp_path / "new.md").read_text().startswith("|")
    assert leftovers(tmp_path) == []


def test_a_regular_output_is_replaced_atomically_with_its_mode(store, tmp_path):
    out = tmp_path / "t.md"
    out.write_text("old\n")
    out.chmod(0o604)
    inode = out.stat().st_ino
    write_output(out, "new\n", [store])
    assert out.read_text() == "new\n" and out.stat().st_mode & 0o777 == 0o604
    assert out.stat().st_ino != inode  # a new file renamed over the old: readers see old or new
    old_umask = os.umask(0o027)
    try:
        write_output(tmp_path / "fresh.md", "x")
    finally:
        os.umask(old_umask)
    assert (tmp_path / "fresh.md").stat().st_mode & 0o777 == 0o640  # as `>` would make it
    assert leftovers(tmp_path) == []


@pytest.mark.parametrize("how", ["copy", "hardlink", "symlink", "wal", "shm", "journal"])
def test_an_output_over_the_input_store_is_refused(monkeypatch, capsys, store, tmp_path, how):
    before = digest(store)
    target = tmp_path / "out.csv"
    if how == "hardlink":
        os.link(store, target)
    elif how == "symlink":
        target.symlink_to(store)
    elif how == "copy":
        target.write_bytes(store.read_bytes())  # a store, under another name
    else:
        target = Path(f"{store}-{how}")
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "runs", store, "-o", target)
    one_line_error(code, err, "refusing")
    assert digest(store) == before


def test_an_output_over_a_spec_or_any_toml_is_refused(monkeypatch, capsys, store, tmp_path):
    spec = tmp_path / "small.toml"
    spec.write_text('name = "small"\nvariants = ["as", "pfaco"]\ndatasets = ["10x10"]\n'
                    'budgets = ["5-3"]\nlimit = 3\nseed = 1\n')  # fmt: skip
    before = spec.read_text()
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", spec, "--store", store,
                           "-o", spec)  # fmt: skip
    one_line_error(code, err, "refusing", str(spec))
    variant = tmp_path / "mine.toml"
    variant.write_text('base = "pfaco"\n')
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", store, "-o", variant)
    one_line_error(code, err, "refusing", "TOML")
    assert spec.read_text() == before and variant.read_text() == 'base = "pfaco"\n'


def test_unwritable_outputs_are_one_line(monkeypatch, capsys, store, tmp_path):
    (tmp_path / "afile").write_text("x")
    for target in (tmp_path / "missing" / "t.md", tmp_path / "afile" / "t.md"):
        code, _, err = run_cli(monkeypatch, capsys, "experiment", "table", store, "-o", target)
        one_line_error(code, err, "cannot write", str(target))
    locked = tmp_path / "locked"
    locked.mkdir()
    (locked / "t.md").write_text("old\n")
    with immutable(locked):
        for name in ("t.md", "new.md"):
            code, _, err = run_cli(monkeypatch, capsys, "experiment", "runs", store, "-o",
                                   locked / name)  # fmt: skip
            one_line_error(code, err, "cannot write", str(locked / name))
    assert (locked / "t.md").read_text() == "old\n" and leftovers(tmp_path) == []


def test_check_output_is_the_one_rule(store, tmp_path):
    assert issubclass(OutputError, AcokitError)
    with pytest.raises(OutputError, match="input"):
        check_output(store.parent / "." / store.name, [store])
    fifo = special(tmp_path / "p", "fifo")
    with pytest.raises(OutputError, match="FIFO"):
        check_output(fifo)
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    with pytest.raises(OutputError, match="loop"):
        check_output(loop)
    check_output(tmp_path / "new.md")  # a new file in a writable folder: fine
    assert not (tmp_path / "new.md").exists() and leftovers(tmp_path) == []


# ------------------------------------------------------------ 9. plot over its own input


@pytest.mark.parametrize("command", ["cd", "history", "ecdf", "ablation"])
def test_plot_never_writes_over_its_store(monkeypatch, capsys, store, tmp_path, command):
    copy = tmp_path / "s.svg"
    copy.write_bytes(store.read_bytes())  # cp s.sqlite s.svg; acokit plot cd s.svg -o s.svg
    before = digest(copy)
    code, _, err = run_cli(monkeypatch, capsys, "plot", command, copy, "-o", copy)
    one_line_error(code, err, "refusing")
    link = tmp_path / "link.svg"
    link.symlink_to(store)
    code, _, err = run_cli(monkeypatch, capsys, "plot", command, store, "-o", link)
    one_line_error(code, err, "refusing")
    assert digest(copy) == before and link.is_symlink() and leftovers(tmp_path) == []


def test_plot_refuses_its_map_before_solving(monkeypatch, capsys, tmp_path):
    the_map = tmp_path / "m.png"  # a map file, whatever its name
    the_map.write_text(LINE_MAP)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "convergence", the_map, "--start", "0,0",
                           "--goal", "3,2", "-r", "2", "-o", the_map)  # fmt: skip
    one_line_error(code, err, "refusing", "input")  # one line: no run's progress line before it
    assert the_map.read_text() == LINE_MAP


@pytest.mark.timeout(30)
def test_plot_figures_follow_the_rule(monkeypatch, capsys, store, tmp_path):
    fifo = special(tmp_path / "f.svg", "fifo")
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", store, "-o", fifo)
    one_line_error(code, err, "FIFO")
    assert same_kind(fifo, "fifo")
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", store, "-o",
                           tmp_path / "missing" / "cd.svg")  # fmt: skip
    one_line_error(code, err, "cannot write")
    real = tmp_path / "real.svg"
    real.write_text("old")
    link = tmp_path / "cd.svg"
    link.symlink_to(real)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", store, "-o", link, "-q")
    assert code == 0, err
    assert link.is_symlink() and real.read_text().startswith("<?xml")
    assert leftovers(tmp_path) == []


# ------------------------------------------- 8. unwritable outputs, bad CSV, bad mathtext


def test_unwritable_plot_output_is_one_line_before_solving(monkeypatch, capsys, tmp_path):
    (tmp_path / "m.map").write_text(LINE_MAP)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "convergence", tmp_path / "m.map",
                           "--start", "0,0", "--goal", "3,2", "-r", "2",
                           "-o", tmp_path / "missing" / "c.png")  # fmt: skip
    one_line_error(code, err, "cannot write")  # one line: nothing ran before the check


@pytest.mark.timeout(30)
def test_experiment_ioh_follows_the_rule(monkeypatch, capsys, store, tmp_path):
    (tmp_path / "afile").write_text("x")
    fifo = special(tmp_path / "fifo", "fifo")
    for target, needle in ((tmp_path / "afile", "not a folder"), (fifo, "not a folder"),
                           (tmp_path / "missing" / "ioh", "cannot write")):  # fmt: skip
        code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", store, "-o", target)
        one_line_error(code, err, needle, str(target))
    assert same_kind(fifo, "fifo") and (tmp_path / "afile").read_text() == "x"
    out = tmp_path / "ioh"
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", store, "-o", out)
    assert code == 0, err
    dat = next(out.rglob("*.dat"))
    dat.unlink()
    os.mkfifo(dat)  # a FIFO planted where a file goes: refused, never opened
    code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", store, "-o", out)
    one_line_error(code, err, "FIFO")
    assert same_kind(dat, "fifo")
    with immutable(out):
        code, _, err = run_cli(monkeypatch, capsys, "experiment", "ioh", store, "-o", out)
        one_line_error(code, err)
    assert leftovers(tmp_path) == []


def test_ablate_plot_is_checked_before_any_run(monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)
    Path("b.toml").write_text('base = "pfaco"\nparams = { "adpi.gain" = 3.0 }\n')
    fifo = special(tmp_path / "p.png", "fifo")
    for plot, needle in (("missing/p.png", "cannot write"), ("p.png", "FIFO")):
        code, _, err = run_cli(monkeypatch, capsys, "ablate", "--from", "pfaco", "--to", "b.toml",
                               "--dataset", "10x10", "--limit", "2", "--budget", "5-3",
                               "--workers", "1", "--plot", plot)  # fmt: skip
        one_line_error(code, err, needle)  # one line: no step's progress line came before
    assert same_kind(fifo, "fifo")
    code, _, err = run_cli(monkeypatch, capsys, "ablate", "--plot", "q.png")  # not ignored
    one_line_error(code, err, "--from and --to")


@pytest.mark.parametrize("content", [b'a,b\n1,2,3,4\n"x', b"\xc8\x00\xff" * 40, b"",
                                     b"variant,length\nas,1\n"])  # fmt: skip
def test_a_malformed_runs_csv_is_one_line(monkeypatch, capsys, tmp_path, content):
    bad = tmp_path / "runs.csv"
    bad.write_bytes(content)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", bad, "-o", tmp_path / "cd.svg")
    one_line_error(code, err, "runs.csv")
    assert not (tmp_path / "cd.svg").exists()


def test_a_title_mathtext_cannot_parse_is_one_line(monkeypatch, capsys, store, tmp_path):
    out = tmp_path / "cd.svg"
    out.write_text("old")
    code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", store, "-o", out,
                           "--title", r"$\foo$")  # fmt: skip
    one_line_error(code, err, "--title", r"$\foo$", r"\$")
    assert out.read_text() == "old" and leftovers(tmp_path) == []
    (tmp_path / "m.map").write_text(LINE_MAP)
    code, _, err = run_cli(monkeypatch, capsys, "plot", "convergence", tmp_path / "m.map",
                           "--start", "0,0", "--goal", "3,2", "-r", "2", "-o", out,
                           "--title", r"gap $\alpha_$")  # fmt: skip
    one_line_error(code, err, "--title")  # before solving: no progress line
    # an escaped dollar, or a valid formula, draws
    for title in (r"cost \$5", r"$\alpha$ = 0.3"):
        code, _, err = run_cli(monkeypatch, capsys, "plot", "cd", store, "-o", out, "--title",
                               title, "-q")  # fmt: skip
        assert code == 0, err


def test_bad_mathtext_anywhere_in_a_figure_is_one_line_from_save(tmp_path):
    from matplotlib.figure import Figure

    from acokit.figures import style

    fig = Figure()
    fig.add_subplot().set_xlabel(r"$\frac{1}$")  # e.g. a variant named so, as a label
    with pytest.raises(ConfigError, match="mathtext") as info:
        style.save(fig, tmp_path / "f.png")
    assert "\n" not in str(info.value) and list(tmp_path.iterdir()) == []


# ------------------------------------------------------------------- 2. tune's outputs

TINY = """\
name = "tiny"
base = "pfaco"
train = [{ path = "10x10", limit = 5 }]
budget = "5-3"
trials = 2
seed = 1
params = ["evaporation.rho"]
"""


@pytest.fixture(scope="module")
def tuned(tmp_path_factory) -> Path:
    """A folder where `acokit tune tiny.toml` ran: tiny.toml, tiny.sqlite, tiny-best.toml."""
    from acokit.tune import tune

    folder = tmp_path_factory.mktemp("tuned")
    (folder / "tiny.toml").write_text(TINY)
    tune(folder / "tiny.toml", folder / "tiny.sqlite", best=folder / "tiny-best.toml", workers=1)
    return folder


def copy_of(tuned: Path, tmp_path: Path) -> Path:
    for name in ("tiny.toml", "tiny.sqlite", "tiny-best.toml"):
        (tmp_path / name).write_bytes((tuned / name).read_bytes())
    return tmp_path


def test_tune_best_over_its_spec_store_or_input_is_refused_before_tuning(monkeypatch, capsys,
                                                                         tmp_path):  # fmt: skip
    monkeypatch.chdir(tmp_path)
    Path("tiny.toml").write_text(TINY)
    Path("base.toml").write_text('base = "pfaco"\n')
    Path("uses-base.toml").write_text(TINY.replace('"pfaco"', '"base.toml"'))
    Path("other.sqlite").write_bytes(b"SQLite format 3\x00" + bytes(100))
    for spec, best, needle in (("tiny.toml", "tiny.toml", "input"),
                               ("tiny.toml", "t.sqlite", "refusing"),
                               ("tiny.toml", "other.sqlite", "SQLite"),
                               ("uses-base.toml", "base.toml", "not the best configuration"),
                               ("tiny.toml", "missing/best.toml", "cannot write")):  # fmt: skip
        before = {p.name: digest(p) for p in tmp_path.iterdir() if p.is_file()}
        code, _, err = run_cli(monkeypatch, capsys, "tune", spec, "--store", "t.sqlite",
                               "--best", best, "--workers", "1", "-q")  # fmt: skip
        one_line_error(code, err, needle)
        assert {p.name: digest(p) for p in tmp_path.iterdir() if p.is_file()} == before
        assert not Path("t.sqlite").exists()  # refused before the store was made: before tuning


def test_tune_best_over_its_existing_store_is_refused(monkeypatch, capsys, tuned, tmp_path):
    copy_of(tuned, tmp_path)
    monkeypatch.chdir(tmp_path)
    before = digest(Path("tiny.sqlite"))
    code, _, err = run_cli(monkeypatch, capsys, "tune", "tiny.toml", "--best", "tiny.sqlite", "-q")
    one_line_error(code, err, "refusing", "tiny.sqlite")
    assert digest(Path("tiny.sqlite")) == before


@pytest.mark.timeout(30)
@pytest.mark.parametrize("kind", ["device", "fifo", "folder"])
def test_tune_best_never_replaces_a_special_file(monkeypatch, capsys, tmp_path, kind):
    monkeypatch.chdir(tmp_path)
    Path("tiny.toml").write_text(TINY)
    special(tmp_path / "tiny-best.toml", kind)  # the default --best
    code, _, err = run_cli(monkeypatch, capsys, "tune", "tiny.toml", "-q")
    one_line_error(code, err, "tiny-best.toml")
    assert same_kind(tmp_path / "tiny-best.toml", kind) and not Path("tiny.sqlite").exists()


def test_tune_best_overwrites_only_its_own_previous_best(monkeypatch, capsys, tuned, tmp_path):
    copy_of(tuned, tmp_path)
    monkeypatch.chdir(tmp_path)
    own = Path("tiny-best.toml").read_text()
    Path("tiny-best.toml").write_text(own.replace("rho", "rho ").replace("trial", "trial "))
    code, _, err = run_cli(monkeypatch, capsys, "tune", "tiny.toml", "-q")  # resumed: done
    assert code == 0, err
    assert Path("tiny-best.toml").read_text() == own  # its own earlier best: replaced
    # another tune's best, or a hand-written variant, is never overwritten
    Path("other-best.toml").write_text(
        own.replace("'tiny'", "'other'").replace('"tiny-best"', '"other-best"')
    )
    for text in (Path("other-best.toml").read_text(), 'name = "tiny-best"\nbase = "pfaco"\n'):
        Path("tiny-best.toml").write_text(text)
        code, _, err = run_cli(monkeypatch, capsys, "tune", "tiny.toml", "-q")
        one_line_error(code, err, "refusing", "tiny-best.toml", "tune 'tiny'")
        assert Path("tiny-best.toml").read_text() == text


@pytest.mark.parametrize("name", ["../escape", "a/b", "/abs", ".hidden", "", "a\\b", "a b",
                                  "x\n", "c:d", "a" * 201])  # fmt: skip
def test_a_tune_spec_name_must_be_a_plain_file_name(monkeypatch, capsys, tmp_path, name):
    from acokit.tune import TuneSpec

    with pytest.raises(ConfigError, match="'name'"):
        TuneSpec.from_mapping({**tomllib_loads(TINY), "name": name})
    spec = tmp_path / "s.toml"
    spec.write_text(TINY.replace('name = "tiny"', f"name = {toml_string(name)}"))
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(monkeypatch, capsys, "tune", spec, "-q")
    one_line_error(code, err, "'name'")
    assert [p.name for p in tmp_path.iterdir()] == ["s.toml"]


def test_a_tune_spec_name_from_the_file_stem_is_checked_too(monkeypatch, capsys, tmp_path):
    spec = tmp_path / ".hidden.toml"
    spec.write_text(TINY.replace('name = "tiny"\n', ""))
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(monkeypatch, capsys, "tune", spec, "-q")
    one_line_error(code, err, "'name'", ".hidden")
    for good in ("tiny", "Tiny_2-b.v1"):
        from acokit.tune import TuneSpec

        assert TuneSpec.from_mapping({**tomllib_loads(TINY), "name": good}).name == good


def test_a_store_name_with_url_characters_is_taken_literally(tmp_path):
    from acokit.tune import load_study, tune

    folder = tmp_path / "a?b=1#c"
    folder.mkdir()
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY.replace("trials = 2", "trials = 1"))
    store = folder / "t?mode=memory%41{x}.sqlite"
    tune(spec, store, workers=1)
    assert sorted(p.name for p in folder.iterdir() if not p.name.endswith(("-wal", "-shm"))) \
        == ["t?mode=memory%41{x}.sqlite"]  # fmt: skip
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a?b=1#c", "tiny.toml"]
    assert len(load_study(store).trials) == 1


def tomllib_loads(text: str) -> dict:
    import tomllib

    return tomllib.loads(text)


def toml_string(value: str) -> str:
    import json

    return json.dumps(value)  # a JSON string is a TOML basic string
