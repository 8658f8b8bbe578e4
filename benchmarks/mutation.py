"""Mutation testing of acokit's strategy formulas, statistics and sampling (cosmic-ray).

    pip install -e ".[test,mutation]"
    nice -n 15 python benchmarks/mutation.py                # every module of mutation.toml
    nice -n 15 python benchmarks/mutation.py psprs stats    # some of them
    python benchmarks/mutation.py --report                  # the scores so far, no run

What is mutated, by which operators and with which tests: ``benchmarks/mutation.toml``. Per
module, cosmic-ray makes a session (a SQLite work list, kept between runs: a run continues
where the last one stopped; ``--fresh`` starts over), the tree's tests run once unmutated (the
baseline: they must pass, and their time sets the per-mutant timeout), then each mutant in turn
is written into the module file, the module's test command runs, and the file is restored.
``--budget`` stops before a mutant that would start after that many minutes;
``--retest-survivors`` runs the surviving mutants again with the module's tests as they are
now (after tests were added for them).

The tests run on *this* tree's code: ``src`` and ``plugins`` of the tree first on PYTHONPATH,
and (unless set) ``ACOKIT_CACHE_DIR`` / ``NUMBA_CACHE_DIR`` in the session folder, so that the
mutants' compiled kernels never land in your own cache. Run it in a git worktree of the
committed code (``git worktree add /tmp/mut HEAD``; ``--root /tmp/mut``), not in a tree being
edited: the module files are rewritten while a mutant is tested. The script refuses a module
file with uncommitted changes. ``--python`` runs the tests with another interpreter (one with
acokit's test extras, when cosmic-ray lives in an environment of its own).

tests/test_speed_invariants.py (recorded hashes: same-machine determinism, a guard for speed
work) is excluded from every test command: the score is that of the behaviour tests.
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

HERE = Path(__file__).resolve().parent
CONFIG = HERE / "mutation.toml"
FINGERPRINTS = "tests/test_speed_invariants.py"


def mutable_lines(source: str, functions: list[str] | None = None) -> set[int]:
    """Lines that may be mutated: statements in function bodies (not their docstrings) and
    module-level assignments to UPPER_CASE constants; with ``functions`` (qualified names,
    ``Class.method`` for a method), only the bodies of those functions."""
    tree = ast.parse(source)
    lines: set[int] = set()
    named = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            named[node.name] = node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    named[f"{node.name}.{item.name}"] = item
    if functions is not None:
        unknown = sorted(set(functions) - set(named))
        if unknown:
            sys.exit(f"no such function to mutate: {', '.join(unknown)}")
        roots = [named[f] for f in functions]
    else:
        roots = [tree]
    for root in roots:
        for node in ast.walk(root):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for stmt in node.body:
                    if isinstance(stmt, ast.Expr) and isinstance(stmt.value, ast.Constant):
                        continue  # the docstring
                    lines.update(range(stmt.lineno, stmt.end_lineno + 1))
    if functions is not None:
        return lines
    for stmt in tree.body:
        targets = stmt.targets if isinstance(stmt, ast.Assign) else []
        if targets and all(isinstance(t, ast.Name) and t.id.isupper() for t in targets):
            lines.update(range(stmt.lineno, stmt.end_lineno + 1))
    return lines


def kept(mutation, operators: re.Pattern, lines: set[int]) -> bool:
    name = mutation.operator_name.removeprefix("core/")
    if not operators.fullmatch(name) or mutation.start_pos[0] not in lines:
        return False
    # NumberReplacer makes n + 1 (even occurrences) and n - 1 (odd): keep n + 1
    return not (name == "NumberReplacer" and mutation.occurrence % 2)


def test_command(python: str, run: dict, module: dict) -> list[str]:
    tests = module["tests"]
    if any(t.split("::")[0] == FINGERPRINTS for t in tests):
        sys.exit(f"{FINGERPRINTS} must not be in a mutation test command")
    return [python, "-m", "pytest", *run["pytest-args"], *tests]


def test_env(root: Path, session: Path) -> dict:
    env = dict(os.environ)
    paths = [str(root / "src"), str(root / "plugins")]
    env["PYTHONPATH"] = os.pathsep.join(paths + [p for p in [env.get("PYTHONPATH")] if p])
    env.setdefault("ACOKIT_CACHE_DIR", str(session / "cache" / "acokit"))
    env.setdefault("NUMBA_CACHE_DIR", str(session / "cache" / "numba"))
    return env


def committed(root: Path, path: str) -> bool:
    out = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", path],
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    return not out.strip()


def outcome(result) -> str:
    if result.worker_outcome.value == "skipped":
        return "skipped"
    if result.worker_outcome.value == "no-test":
        return "no-test"
    if result.test_outcome is None or result.test_outcome.value == "incompetent":
        return "incompetent"
    if result.test_outcome.value == "survived":
        return "survived"
    return "timeout" if result.output == "timeout" else "killed"


def summary(db) -> dict:
    counts = {"killed": 0, "survived": 0, "timeout": 0, "incompetent": 0, "pending": 0}
    survivors = []
    done = {job: result for job, result in db.results}
    for item in db.work_items:
        result = done.get(item.job_id)
        if result is None:
            counts["pending"] += 1
            continue
        what = outcome(result)
        if what in counts:
            counts[what] += 1
        if what == "survived":
            m = item.mutations[0]
            survivors.append({"operator": m.operator_name, "occurrence": m.occurrence,
                              "line": m.start_pos[0], "function": m.definition_name,
                              "diff": result.diff})  # fmt: skip
    counts["total"] = sum(counts[k] for k in ("killed", "survived", "timeout", "incompetent"))
    counts["score"] = (
        (counts["killed"] + counts["timeout"]) / counts["total"] if counts["total"] else None
    )
    return {"counts": counts, "survivors": survivors}


def run_module(key, module, run, args, session_dir, deadline):
    from cosmic_ray.commands.init import init
    from cosmic_ray.mutating import mutate_and_test
    from cosmic_ray.testing import run_tests
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult

    root = args.root
    path = module["path"]
    if not committed(root, path):
        sys.exit(f"{path} has uncommitted changes in {root}: mutate committed code only")
    db_path = session_dir / f"{key}.sqlite"
    meta_path = session_dir / f"{key}.json"
    source = (root / path).read_text()
    functions = module.get("functions")
    digest = hashlib.sha256((source + repr(functions)).encode()).hexdigest()[:16]
    if functions is None:  # the digest of sessions begun before "functions" existed
        digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    if args.fresh or meta.get("digest") != digest or not db_path.exists():
        db_path.unlink(missing_ok=True)
        operators = re.compile("|".join(f"(?:{o})" for o in run["operators"]))
        lines = mutable_lines(source, functions)
        with use_db(str(db_path)) as db:
            init([root / path], db, {})
            skip = WorkResult(output="not mutated here", worker_outcome=WorkerOutcome.SKIPPED)
            dropped = [
                w.job_id for w in db.work_items if not kept(w.mutations[0], operators, lines)
            ]
            db.set_multiple_results(dropped, skip)
        meta = {"digest": digest}
    else:  # a session begun in another worktree names that tree's file: point it at this one
        import sqlite3

        with sqlite3.connect(db_path) as con:
            con.execute("UPDATE mutation_specs SET module_path = ?", (str(root / path),))
    command = test_command(args.python, run, module)
    env = test_env(root, session_dir)
    os.environ.update(env)  # cosmic-ray runs the test command with this process's environment
    cwd = os.getcwd()
    os.chdir(root)
    try:
        if meta.get("command") != command[1:]:  # new session, or the module's tests changed
            if "command" in meta and not args.retest_survivors:
                print(f"[{key}] the tests changed since this session began: its results are "
                      "the old tests' (--retest-survivors, --fresh)", flush=True)  # fmt: skip
            meta.pop("baseline", None)
        if "baseline" not in meta:
            print(f"[{key}] baseline: {' '.join(command[3:])}", flush=True)
            start = time.monotonic()
            outcome_, output = run_tests(" ".join(command), timeout=3600)
            if outcome_.value != "survived":
                sys.exit(f"[{key}] the unmutated tests fail:\n{output[-3000:]}")
            meta["baseline"], meta["command"] = time.monotonic() - start, command[1:]
            meta_path.write_text(json.dumps(meta))
        timeout = max(module.get("timeout-min", run["timeout-min"]),
                      run["timeout-factor"] * meta["baseline"])  # fmt: skip
        with use_db(str(db_path), WorkDB.Mode.open) as db:
            pending = list(db.pending_work_items)
            if args.retest_survivors:  # the survivors again, first, with the tests as they are
                done = {job: result for job, result in db.results}
                survived = {job for job, result in done.items() if outcome(result) == "survived"}
                pending = [w for w in db.work_items if w.job_id in survived] + pending
            print(f"[{key}] {len(pending)} mutants to test, timeout {timeout:.0f} s "
                  f"(baseline {meta['baseline']:.0f} s)", flush=True)  # fmt: skip
            for n, item in enumerate(pending, 1):
                if deadline is not None and time.monotonic() > deadline:
                    print(f"[{key}] budget spent: {len(pending) - n + 1} mutants left", flush=True)
                    break
                start = time.monotonic()
                result = mutate_and_test(item.mutations, " ".join(command), timeout)
                db.set_result(item.job_id, result)
                m = item.mutations[0]
                print(f"[{key}] {n}/{len(pending)} {outcome(result):8} line {m.start_pos[0]:4} "
                      f"{m.operator_name.removeprefix('core/')} ({time.monotonic() - start:.0f} s)",
                      flush=True)  # fmt: skip
                if (root / path).read_text() != source:
                    (root / path).write_text(source)
                    sys.exit(f"[{key}] {path} was left mutated; restored, stopping")
    finally:
        os.chdir(cwd)


def report(keys, modules, session_dir) -> dict:
    from cosmic_ray.work_db import WorkDB, use_db

    out = {}
    for key in keys:
        db_path = session_dir / f"{key}.sqlite"
        if not db_path.exists():
            continue
        with use_db(str(db_path), WorkDB.Mode.open) as db:
            out[key] = summary(db) | {"path": modules[key]["path"]}
    print("| module | killed | survived | timeout | incompetent | total | not run | score |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for s in out.values():
        c = s["counts"]
        score = "-" if c["score"] is None else f"{100 * c['score']:.1f}%"
        print(f"| `{s['path']}` | {c['killed']} | {c['survived']} | {c['timeout']} | "
              f"{c['incompetent']} | {c['total']} | {c['pending']} | {score} |")  # fmt: skip
    for key, s in out.items():
        for sv in s["survivors"]:
            print(f"\nSURVIVED {key} line {sv['line']} ({sv['function']}) {sv['operator']} "
                  f"#{sv['occurrence']}\n{sv['diff']}")  # fmt: skip
    return out


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("modules", nargs="*", help="keys of mutation.toml [modules] (all)")
    parser.add_argument(
        "--root",
        type=Path,
        default=HERE.parent,
        help="the tree to mutate (a git worktree of the committed code)",
    )
    parser.add_argument("--python", default=sys.executable, help="interpreter for the tests")
    parser.add_argument(
        "--sessions",
        type=Path,
        default=None,
        help="session folder (default: a temp folder named after --root)",
    )
    parser.add_argument("--budget", type=float, default=None, help="minutes, all modules")
    parser.add_argument("--fresh", action="store_true", help="start the sessions over")
    parser.add_argument("--retest-survivors", action="store_true",
                        help="test the surviving mutants again, first (after new tests)")  # fmt: skip
    parser.add_argument("--report", action="store_true", help="only print the scores so far")
    parser.add_argument("--json", type=Path, default=None, help="write the scores here too")
    args = parser.parse_args(argv)
    args.root = args.root.resolve()
    config = tomllib.loads(CONFIG.read_text())
    modules, run = config["modules"], config["run"]
    keys = args.modules or list(modules)
    unknown = sorted(set(keys) - set(modules))
    if unknown:
        parser.error(f"not in {CONFIG.name}: {', '.join(unknown)}")
    tag = hashlib.sha256(str(args.root).encode()).hexdigest()[:8]
    session_dir = args.sessions or Path(tempfile.gettempdir()) / f"acokit-mutation-{tag}"
    session_dir.mkdir(parents=True, exist_ok=True)
    if not args.report:
        deadline = None if args.budget is None else time.monotonic() + 60 * args.budget
        for key in keys:
            if deadline is not None and time.monotonic() > deadline:
                print(f"[{key}] not started: budget spent", flush=True)
                continue
            run_module(key, modules[key], run, args, session_dir, deadline)
    out = report(keys, modules, session_dir)
    if args.json:
        args.json.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
