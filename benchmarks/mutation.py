"""Mutation testing of the modules whose numbers everything else trusts (``make mutate``, docs/mutation.md).

For each module of ``benchmarks/mutation.toml`` this runs mutmut in a work folder of its own,
``outputs/mutation/<module>/``: the repository's ``opener_cad/``, ``tests/``, ``rules/`` and
``pyproject.toml`` are linked there, and a ``setup.cfg`` written for the module tells mutmut to mutate
that one file and to select tests only from the module's list. mutmut then runs each mutant against
the tests of that list that called the mutated function (per-function test selection, from its own
stats run), stopping at the first failure.

The verdicts are read back from mutmut's records; a surviving mutant listed in
``benchmarks/mutation-equivalents.toml`` (matched by its function and its diff, not by a line number)
counts as equivalent and leaves the score's denominator. The score per module, every survivor with its
file and line, the equivalents with their reasons and the times are printed, stored in
``benchmarks/mutation-results.json`` (one entry per module, so a run of one module updates its entry)
and rendered into ``benchmarks/mutation-report.md``.

    python benchmarks/mutation.py                                  # every module
    python benchmarks/mutation.py --module opener_cad/frame.py     # one module (repeatable)
    python benchmarks/mutation.py --module frame --keep            # mutmut tests only what changed since

mutmut does not mutate decorated functions (``@property``) nor module-level constants; the report
lists them per module so that what lies outside the score is in view.
"""

from __future__ import annotations

import argparse
import ast
import fnmatch
import json
import os
import resource
import shutil
import subprocess
import sys
import time
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "benchmarks" / "mutation.toml"
EQUIVALENTS = ROOT / "benchmarks" / "mutation-equivalents.toml"
RESULTS = ROOT / "benchmarks" / "mutation-results.json"
REPORT = ROOT / "benchmarks" / "mutation-report.md"
WORK = ROOT / "outputs" / "mutation"
LINKED = ("opener_cad", "tests", "rules", "pyproject.toml")
TARGET = 95.0  # % per module, equivalents excluded (issue 13)
MAX_EQUIVALENT_SHARE = 5.0  # % of a module's mutants

#: mutmut's verdicts that count as detected (a timeout or a kill by signal is a changed behaviour too).
DETECTED = ("killed", "timeout", "segfault", "caught by type check")


# ----------------------------------------------------------------------------
# the configuration

def load_modules() -> list[dict]:
    data = tomllib.loads(CONFIG.read_text(encoding="utf-8"))
    if data.get("format") != 1:
        raise SystemExit(f"{CONFIG}: format = 1 expected")
    modules = data["module"]
    for m in modules:
        if not (ROOT / m["path"]).is_file():
            raise SystemExit(f"{CONFIG}: no such module {m['path']}")
        for t in m["tests"]:
            if not (ROOT / t.split("::")[0]).is_file():
                raise SystemExit(f"{CONFIG}: {m['path']}: no such test file {t}")
    return modules


def load_equivalents() -> list[dict]:
    if not EQUIVALENTS.is_file():
        return []
    items = tomllib.loads(EQUIVALENTS.read_text(encoding="utf-8")).get("equivalent", [])
    for e in items:
        for key in ("module", "function", "before", "after", "reason"):
            if not str(e.get(key, "")).strip():
                raise SystemExit(f"{EQUIVALENTS}: an entry without {key!r}: {e}")
    return items


def slug(path: str) -> str:
    return path.removeprefix("opener_cad/").removesuffix(".py").replace("/", ".")


def select(modules: list[dict], wanted: list[str]) -> list[dict]:
    if not wanted:
        return modules
    out = []
    for w in wanted:
        found = [m for m in modules if w in (m["path"], slug(m["path"]), Path(m["path"]).name, Path(m["path"]).stem)]
        if not found:
            known = ", ".join(m["path"] for m in modules)
            raise SystemExit(f"--module {w}: not a module of {CONFIG.name} (they are {known})")
        out += [m for m in found if m not in out]
    return out


# ----------------------------------------------------------------------------
# mutant names: opener_cad.frame.x_eq20_width__mutmut_3, opener_cad.frame.xǁOpenerFrameǁgap_at__mutmut_2

def dotted(path: str) -> str:
    return path.removesuffix(".py").replace("/", ".")


def function_of(key: str, path: str) -> str:
    """'eq20_width' or 'OpenerFrame.gap_at' from a mutant's name."""
    mangled = key[len(dotted(path)) + 1:].rsplit("__mutmut_", 1)[0]
    if mangled.startswith("xǁ"):
        return ".".join(mangled[2:].split("ǁ"))
    return mangled.removeprefix("x_")


def mutant_glob(path: str, function: str) -> str:
    cls, _, name = function.rpartition(".")
    mangled = f"xǁ{cls}ǁ{name}" if cls else f"x_{name}"
    return f"{dotted(path)}.{mangled}__mutmut_*"


def in_scope(function: str, module: dict, key: str | None = None) -> bool:
    wanted = module.get("functions")
    if wanted and not any(fnmatch.fnmatchcase(function, w) for w in wanted):
        return False
    return key is None or sampled(key, module)


def sampled(key: str, module: dict) -> bool:
    """With ``sample = "05"`` a module's mutants are those numbered ...0 and ...5 within each function
    (1 in 5, spread over every function and every kind of mutation); without it, all of them."""
    digits = module.get("sample")
    return not digits or key.rsplit("__mutmut_", 1)[1][-1] in digits


def sample_globs(module: dict) -> list[str]:
    """mutmut name patterns of the mutants :func:`sampled` keeps (every function of the module, or those
    of ``functions``)."""
    bases = ([mutant_glob(module["path"], f).removesuffix("*") for f in module["functions"]]
             if module.get("functions") else [f"{dotted(module['path'])}.*__mutmut_"])
    return [b + "*" + d for b in bases for d in module["sample"]]


# ----------------------------------------------------------------------------
# one module

def write_workdir(module: dict, keep: bool) -> Path:
    work = WORK / slug(module["path"])
    if work.exists() and not keep:
        shutil.rmtree(work)
    work.mkdir(parents=True, exist_ok=True)
    for name in LINKED:
        link = work / name
        if not link.is_symlink():
            link.symlink_to(ROOT / name)
    lines = ["[mutmut]", "source_paths = opener_cad", f"only_mutate = {module['path']}", "also_copy = rules/",
             "pytest_add_cli_args_test_selection ="]
    lines += [f"    {t}" for t in module["tests"]]
    # no cache folder in the copies; forkserver: every mutant's worker is forked from a process that has
    # imported the tests but run none, so no OCCT thread pool or build cache is shared between mutants
    # a mutant that makes a search run on is stopped after 5 times its tests' CPU time (mutmut's
    # default of 15 costs minutes per such mutant on two shared cores); the limit is CPU time, so a
    # busy machine does not stop a mutant early
    lines += ["pytest_add_cli_args =", "    -p", "    no:cacheprovider", "process_isolation = forkserver",
              "use_git_change_detection = false", "timeout_multiplier = 5", ""]
    (work / "setup.cfg").write_text("\n".join(lines), encoding="utf-8")
    return work


#: mutmut 3.10's fork server stops a mutant after half its CPU-time limit of *wall* time as well as at the
#: limit itself (RLIMIT_CPU). On two cores shared with DEM runs at a higher priority, a mutant under
#: ``nice -n 19`` may get a few per cent of a core, so that wall-clock stop turns slow survivors into
#: "timeouts", counted as detected. mutmut is therefore started through this launcher, which stretches the
#: wall-clock stop by WALL_STRETCH: the kernel's CPU-time limit decides what runs on too long, and the
#: stretched wall stop only ends a mutant that hangs without using the CPU.
WALL_STRETCH = 100
LAUNCHER = f"""
import sys
import mutmut.workers.isolation as isolation
from mutmut.__main__ import cli
_register = isolation.register_timeout
isolation.register_timeout = lambda pid, seconds: _register(pid, seconds * {WALL_STRETCH})
sys.argv[0] = "mutmut"
cli()
"""


def run_mutmut(module: dict, work: Path, max_children: int, names: list[str]) -> tuple[float, float]:
    """Run ``mutmut run`` in ``work`` (through :data:`LAUNCHER`); (wall s, CPU s of the children)."""
    argv = [sys.executable, "-c", LAUNCHER, "run", "--max-children", str(max_children)]
    if names:
        argv += names
    elif module.get("sample"):
        argv += sample_globs(module)
    elif module.get("functions"):
        argv += [mutant_glob(module["path"], f) for f in module["functions"]]
    env = dict(os.environ, PYTHONHASHSEED="0")  # the same order of a mutant's tests on every run
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    with open(work / "mutmut.log", "w", encoding="utf-8") as log:
        done = subprocess.run(argv, cwd=work, env=env, stdout=log, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        tail = (work / "mutmut.log").read_text(encoding="utf-8", errors="replace")[-3000:]
        raise SystemExit(f"mutmut failed on {module['path']} (exit {done.returncode}); the end of "
                         f"{work / 'mutmut.log'}:\n{tail}")
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return wall, cpu


def recheck(module: dict, entry: dict, work: Path, equivalents: list[dict]) -> tuple[dict, float, float]:
    """Test each survivor of the module's last run again against its tests as they are now.

    mutmut's own update (``--keep``) retests every mutant of every function that a new or changed test
    reaches; when tests were only added or strengthened since the last run of an unchanged module, a
    killed mutant stays killed, so only the survivors need a new run. This names them to ``mutmut run``
    in the module's work folder: mutmut copies the tests afresh, runs its call records again for the new
    or changed tests, and tests each named mutant against the tests that call its function, as in a full
    run. A survivor in the equivalents list is not run. The "timeouts" of a run made before mutmut was
    started through LAUNCHER (whose wall-clock stop may have ended slow survivors) are named too.
    Returns the entry with the verdicts updated, and the wall and CPU time."""
    copied = work / "mutants" / module["path"]
    if not copied.is_file():
        raise SystemExit(f"--recheck {module['path']}: no mutants folder in {work}: run the module first")
    changed = subprocess.run(["git", "log", "-1", "--format=%ct", "--", module["path"]], cwd=ROOT,
                             capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", module["path"]], cwd=ROOT).returncode
    if dirty or (changed and int(changed) > copied.stat().st_mtime):
        raise SystemExit(f"--recheck {module['path']}: the module changed since its run: run it again")
    (work / "recheck-interrupted").write_text("a --recheck began and did not finish\n", encoding="utf-8")
    write_workdir(module, keep=True)  # the module's test list and mutmut settings as they are now
    verdicts = read_verdicts(module, work)
    first = summarise(module, verdicts, equivalents)
    names = [s["name"] for s in first["survivors"]]
    if not entry.get("cpu_time_stops"):
        names += [v["name"] for v in verdicts if v["status"] == "timeout"]
    wall = cpu = 0.0
    if names:
        # mutmut may drop every earlier verdict when its settings or call records changed since the run
        # (it then plans a full run); the verdicts of the mutants not named are put back as they were
        meta = work / "mutants" / (module["path"] + ".meta")
        kept = json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"]
        wall, cpu = run_mutmut(module, work, 1, names)
        data = json.loads(meta.read_text(encoding="utf-8"))
        for key, code in kept.items():
            if key not in names and code is not None and data["exit_code_by_key"].get(key) is None:
                data["exit_code_by_key"][key] = code
        meta.write_text(json.dumps(data), encoding="utf-8")
    after = read_verdicts(module, work)
    out = dict(entry, **summarise(module, after, equivalents))
    out.update(rechecked=len(names), cpu_time_stops=True,
               rechecked_detected=sum(v["name"] in names and v["status"] in DETECTED for v in after))
    return out, wall, cpu


def read_verdicts(module: dict, work: Path) -> list[dict]:
    """Every mutant of the module in scope: name, function, line, status, and the diff of a survivor."""
    here = os.getcwd()
    os.chdir(work)
    try:
        from mutmut import configuration
        from mutmut.mutation.data import SourceFileMutationData
        from mutmut.mutation.diff_apply import get_diff_for_mutant
        from mutmut.stats import status_by_exit_code

        configuration.reset_config()
        data = SourceFileMutationData(path=Path(module["path"]))
        data.load()
        out = []
        for key, code in data.exit_code_by_key.items():
            function = function_of(key, module["path"])
            if not in_scope(function, module, key):
                continue
            span = data.source_span_by_key.get(key)
            item = {"name": key, "function": function, "line": span.start_line if span else None,
                    "status": status_by_exit_code[code]}
            if item["status"] not in DETECTED or item["status"] == "timeout":
                diff = get_diff_for_mutant(key, path=Path(module["path"])).splitlines()
                item["before"] = "\n".join(x[1:].strip() for x in diff if x.startswith("-") and not x.startswith("---"))
                item["after"] = "\n".join(x[1:].strip() for x in diff if x.startswith("+") and not x.startswith("+++"))
            out.append(item)
        return sorted(out, key=lambda m: (m["line"] or 0, m["name"]))
    finally:
        os.chdir(here)


def _norm(text: str) -> str:
    return "\n".join(line.strip() for line in text.strip().splitlines())


def summarise(module: dict, verdicts: list[dict], equivalents: list[dict]) -> dict:
    mine = [e for e in equivalents if e["module"] == module["path"]]
    used = set()
    survivors, equivalent, detected = [], [], 0
    # an interrupted run leaves mutants "not checked": they are counted apart, not as survivors
    not_checked = sum(v["status"] == "not checked" for v in verdicts)
    verdicts = [v for v in verdicts if v["status"] != "not checked"]
    for v in verdicts:
        if v["status"] in DETECTED:
            detected += 1
            continue
        match = next((i for i, e in enumerate(mine) if e["function"] == v["function"]
                      and _norm(e["before"]) == _norm(v["before"]) and _norm(e["after"]) == _norm(v["after"])), None)
        if match is not None and v["status"] == "survived":
            used.add(match)
            equivalent.append(dict(v, reason=mine[match]["reason"].strip()))
        else:
            survivors.append(v)
    total = len(verdicts)
    scored = total - len(equivalent)
    stale = [dict(e) for i, e in enumerate(mine) if i not in used]
    return {
        "module": module["path"], "tests": module["tests"], "functions": module.get("functions", []),
        "sample": module.get("sample", ""),
        "mutants": total, "detected": detected, "survived": len(survivors), "equivalent": len(equivalent),
        "by_status": {s: sum(v["status"] == s for v in verdicts) for s in sorted({v["status"] for v in verdicts})},
        "score": round(100.0 * detected / scored, 2) if scored else 100.0,
        "equivalent_share": round(100.0 * len(equivalent) / total, 2) if total else 0.0,
        "not_checked": not_checked,
        "survivors": survivors, "equivalents": equivalent, "stale_equivalents": stale,
        "unmutated": unmutated(module["path"]),
    }


def unmutated(path: str) -> dict:
    """What mutmut leaves alone in a module: decorated functions and module-level constants."""
    tree = ast.parse((ROOT / path).read_text(encoding="utf-8"))
    decorated, constants = [], []

    def plain(d):
        return isinstance(d, ast.Name) and d.id in ("staticmethod", "classmethod")

    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            inner = node.body if isinstance(node, ast.ClassDef) else []
            for f in [node] + inner:
                if isinstance(f, ast.FunctionDef) and f.decorator_list and not all(plain(d) for d in f.decorator_list):
                    decorated.append(f"{node.name}.{f.name}" if f is not node else f.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            constants += [t.id for t in targets if isinstance(t, ast.Name)]
    return {"decorated": decorated, "constants": constants}


# ----------------------------------------------------------------------------
# output

def print_module(r: dict) -> None:
    flag = "" if r["score"] >= TARGET else f"  (below the {TARGET:g} % target)"
    print(f"{r['module']}: {r['score']:.1f} %  ({r['mutants']} mutants: {r['detected']} killed, "
          f"{r['survived']} survived, {r['equivalent']} equivalent){flag}")
    for s in r["survivors"]:
        change = f"{s['before']}  ->  {s['after']}".replace("\n", " / ")
        print(f"    survived [{s['status']}] {r['module']}:{s['line']}  {s['name']}\n        {change}")
    for e in r["stale_equivalents"]:
        print(f"    equivalents list: no surviving mutant matches {e['function']}: {e['before']!r} -> {e['after']!r}")
    if r["equivalent_share"] > MAX_EQUIVALENT_SHARE:
        print(f"    equivalents are {r['equivalent_share']:.1f} % of the mutants (at most {MAX_EQUIVALENT_SHARE:g} %)")


def reapply_equivalents(entry: dict, equivalents: list[dict]) -> dict:
    """The entry with the equivalents list as it is now: a survivor it names counts as equivalent,
    an equivalent it no longer names as a survivor (the mutants themselves are not run again)."""
    mine = [e for e in equivalents if e["module"] == entry["module"]]
    survivors, equivalent, used = [], [], set()
    for v in entry["survivors"] + entry["equivalents"]:
        match = next((i for i, e in enumerate(mine) if e["function"] == v["function"]
                      and _norm(e["before"]) == _norm(v.get("before", "")) and _norm(e["after"]) == _norm(v.get("after", ""))
                      and v["status"] == "survived"), None)
        if match is None:
            survivors.append({k: x for k, x in v.items() if k != "reason"})
        else:
            used.add(match)
            equivalent.append(dict(v, reason=mine[match]["reason"].strip()))
    out = dict(entry, survivors=sorted(survivors, key=lambda m: (m["line"] or 0, m["name"])),
               equivalents=sorted(equivalent, key=lambda m: (m["line"] or 0, m["name"])),
               survived=len(survivors), equivalent=len(equivalent),
               stale_equivalents=[dict(e) for i, e in enumerate(mine) if i not in used])
    scored = out["mutants"] - out["equivalent"]
    out["score"] = round(100.0 * out["detected"] / scored, 2) if scored else 100.0
    out["equivalent_share"] = round(100.0 * out["equivalent"] / out["mutants"], 2) if out["mutants"] else 0.0
    return out


def state_of(module: dict) -> str:
    """Whether the module's entry was measured against its code and tests as they are now: "current",
    "tests changed since" (the tests mutmut copied into the work folder differ from the tests now) or
    "code changed since"; "not measured" without a work folder."""
    work = WORK / slug(module["path"]) / "mutants"
    copied = work / module["path"]
    if not copied.is_file():
        return "not measured"
    changed = subprocess.run(["git", "log", "-1", "--format=%ct", "--", module["path"]], cwd=ROOT,
                             capture_output=True, text=True).stdout.strip()
    dirty = subprocess.run(["git", "diff", "--quiet", "HEAD", "--", module["path"]], cwd=ROOT).returncode
    if dirty or (changed and int(changed) > copied.stat().st_mtime):
        return "code changed since"
    if (work.parent / "recheck-interrupted").is_file():
        return "tests changed since"
    for t in module["tests"]:
        f = t.split("::")[0]
        if not (work / f).is_file() or (work / f).read_bytes() != (ROOT / f).read_bytes():
            return "tests changed since"
    return "current"


def _cell(text: str) -> str:
    return "`" + text.replace("\n", " / ").replace("|", "\\|").replace("`", "'") + "`" if text else "(removed)"


def render(results: dict, configured: list[dict] | None = None) -> str:
    rows = [results[k] for k in sorted(results)]
    total = {k: sum(r[k] for r in rows) for k in ("mutants", "detected", "survived", "equivalent")}
    scored = total["mutants"] - total["equivalent"]
    out = ["# Mutation-testing report", "",
           "Written by `python benchmarks/mutation.py` (`make mutate`; `docs/mutation.md` says how it works "
           "and how to read it) from `benchmarks/mutation-results.json`. Do not edit by hand: a re-run "
           "writes it again.", "",
           f"mutmut {rows[0]['mutmut'] if rows else '?'}; score = detected / (mutants - equivalent); "
           f"target {TARGET:g} % per module, equivalents at most {MAX_EQUIVALENT_SHARE:g} % of a module's mutants.", "",
           "| module | mutants | killed | survived | equivalent | score |", "|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        scope = (" (" + ", ".join(r["functions"]) + ")" if r["functions"] else "") + (
            f" (sample: mutants numbered ...{' and ...'.join(r['sample'])} in each function)" if r.get("sample") else "")
        out.append(f"| `{r['module']}`{scope} | "
                   f"{r['mutants']} | {r['detected']} | {r['survived']} | {r['equivalent']} | {r['score']:.1f} % |")
    out.append(f"| all | {total['mutants']} | {total['detected']} | {total['survived']} | {total['equivalent']} | "
               f"{100.0 * total['detected'] / scored if scored else 100.0:.1f} % |")
    missing = [m["path"] for m in configured or [] if m["path"] not in results]
    stale = [(r["module"], r["state"]) for r in rows if r.get("state", "current") != "current"]
    if missing or stale:
        out += ["", "Not every entry is of the code and tests as they are now:", ""]
        out += [f"- `{m}`: not measured" for m in missing]
        out += [f"- `{m}`: {st} (tests were only added or made stricter since: its score is a lower bound)"
                if st == "tests changed since" else f"- `{m}`: {st}" for m, st in stale]
    out += ["", "'killed' counts every detected mutant: failed tests, and the few timeouts "
            "(a mutant that makes a loop run on is detected too); the verdicts by mutmut's own names are in "
            "the results file.", "", "## Survivors", ""]
    survivors = [(r, s) for r in rows for s in r["survivors"]]
    if not survivors:
        out.append("None.")
    for r, s in survivors:
        out.append(f"- `{r['module']}:{s['line']}` `{s['name']}` ({s['status']}): "
                   f"{_cell(s['before'])} → {_cell(s['after'])}")
    out += ["", "## Equivalent mutants", "",
            "Listed in `benchmarks/mutation-equivalents.toml` (matched by function and diff), each with the "
            "reason it cannot change a result.", ""]
    for r in rows:
        for e in r["equivalents"]:
            out.append(f"- `{r['module']}:{e['line']}` `{e['name']}`: {_cell(e['before'])} → {_cell(e['after'])}. "
                       f"{e['reason']}")
        for e in r["stale_equivalents"]:
            out.append(f"- stale entry (no surviving mutant matches it): `{r['module']}` {e['function']}: "
                       f"{_cell(e['before'])} → {_cell(e['after'])}")
    out += ["", "## Outside mutmut's reach", "",
            "mutmut mutates the bodies of plain functions and methods; it leaves decorated functions "
            "(properties) and module-level constants alone. `docs/mutation.md` names the tests that guard them.", ""]
    for r in rows:
        u = r["unmutated"]
        if u["decorated"] or u["constants"]:
            parts = []
            if u["decorated"]:
                parts.append("properties " + ", ".join(f"`{d}`" for d in u["decorated"]))
            if u["constants"]:
                parts.append("constants " + ", ".join(f"`{c}`" for c in u["constants"]))
            out.append(f"- `{r['module']}`: " + "; ".join(parts))
    out += ["", "## Times of the runs that wrote this report", "",
            "Wall time on the 2-core machine, one mutant at a time under `nice -n 19` (shared with other "
            "work while it ran, so wall times are an upper bound), and the CPU time of mutmut and its "
            "workers: of the last full run of the module, and of the update (`--keep`) that brought it to "
            "the final tests where there was one.", "",
            "| module | tests listed | mutants | full run: wall | CPU | update: wall | CPU |",
            "|---|---:|---:|---:|---:|---:|---:|"]

    def minutes(r, key):
        return f"{r[key] / 60:.1f} min" if r.get(key) is not None else ""

    for r in rows:
        out.append(f"| `{r['module']}` | {len(r['tests'])} | {r['mutants']} | {minutes(r, 'wall_s')} | "
                   f"{minutes(r, 'cpu_s')} | {minutes(r, 'update_wall_s')} | {minutes(r, 'update_cpu_s')} |")
    out.append(f"| all | | {total['mutants']} | {sum(r.get('wall_s') or 0 for r in rows) / 60:.1f} min | "
               f"{sum(r.get('cpu_s') or 0 for r in rows) / 60:.1f} min | | |")
    return "\n".join(out) + "\n"


def store(update) -> dict:
    """Apply ``update`` (a function of the results dict) to the results file as it is now, under a lock:
    runs of different modules at the same time each replace their own entry only."""
    import fcntl

    WORK.mkdir(parents=True, exist_ok=True)
    with open(WORK / ".results.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        results = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.is_file() else {}
        configured = load_modules()
        results = {k: v for k, v in results.items() if any(m["path"] == k for m in configured)}
        update(results)
        tmp = RESULTS.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(results, indent=1, sort_keys=True, ensure_ascii=False) + "\n", encoding="utf-8")
        tmp.replace(RESULTS)
        REPORT.write_text(render(results, configured), encoding="utf-8")
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--module", action="append", default=[],
                    help="a module of benchmarks/mutation.toml (path, or name like 'frame'); repeatable")
    ap.add_argument("--max-children", type=int, default=1,
                    help="mutants tested at once (default 1: the machine has 2 cores and other work comes first)")
    ap.add_argument("--report-only", action="store_true",
                    help="write the report again from the results file (and the work folders' state); run nothing")
    ap.add_argument("--recheck", action="store_true",
                    help="test the last run's survivors again against the module's tests as they are now "
                         "(for tests added since the run of an unchanged module)")
    ap.add_argument("--collect", action="store_true",
                    help="read the verdicts of the module's work folder as they are (an interrupted or a still "
                         "running run) into the results; run nothing")
    ap.add_argument("--keep", action="store_true",
                    help="reuse the work folder and mutmut's records of the last run: mutmut then tests again "
                         "only the mutants of functions whose code or tests changed (development)")
    args = ap.parse_args(argv)
    from importlib.metadata import version

    modules = select(load_modules(), args.module)
    equivalents = load_equivalents()
    results = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.is_file() else {}
    results = {k: v for k, v in results.items() if any(m["path"] == k for m in load_modules())}
    for module in [] if args.report_only else modules:
        results = json.loads(RESULTS.read_text(encoding="utf-8")) if RESULTS.is_file() else {}
        print(f"{module['path']}: mutmut on {len(module['tests'])} test selections "
              f"(log: {(WORK / slug(module['path']) / 'mutmut.log').relative_to(ROOT)})", flush=True)
        if args.collect:
            work = WORK / slug(module["path"])
            for _ in range(10):  # mutmut may be writing its records: read again
                try:
                    r = summarise(module, read_verdicts(module, work), equivalents)
                    break
                except ValueError:
                    time.sleep(2)
            else:
                raise SystemExit(f"--collect {module['path']}: the records in {work} cannot be read")
            # the run began when its setup.cfg was written; its last verdict is the records' time
            meta = work / "mutants" / (module["path"] + ".meta")
            r.update(wall_s=round(meta.stat().st_mtime - (work / "setup.cfg").stat().st_mtime, 1), cpu_s=None,
                     mutmut=version("mutmut"), cpu_time_stops=True, collected=True)
            results = store(lambda res: res.__setitem__(module["path"], r))
            print_module(r)
            continue
        if args.recheck:
            entry = results.get(module["path"])
            if not entry:
                raise SystemExit(f"--recheck {module['path']}: no earlier run in {RESULTS.name}")
            r, wall, cpu = recheck(module, entry, WORK / slug(module["path"]), equivalents)
            r.update(update_wall_s=round(wall, 1), update_cpu_s=round(cpu, 1))
            results = store(lambda res: res.__setitem__(module["path"], r))
            print_module(r)
            print(f"    survivors tested again: {wall / 60:.1f} min wall, {cpu / 60:.1f} min CPU", flush=True)
            (WORK / slug(module["path"]) / "recheck-interrupted").unlink()
            continue
        kept = args.keep and (WORK / slug(module["path"]) / "mutants").is_dir()
        work = write_workdir(module, args.keep)
        wall, cpu = run_mutmut(module, work, args.max_children, [])
        r = summarise(module, read_verdicts(module, work), equivalents)
        previous = results.get(module["path"], {})
        if kept and "wall_s" in previous:  # an update of the last full run: its times stay the full run's
            r.update(wall_s=previous["wall_s"], cpu_s=previous["cpu_s"],
                     update_wall_s=round(wall, 1), update_cpu_s=round(cpu, 1))
        else:
            r.update(wall_s=round(wall, 1), cpu_s=round(cpu, 1))
        # every mutant tested by this run was started through LAUNCHER (with --keep, the kept verdicts
        # are the earlier run's)
        r.update(mutmut=version("mutmut"), cpu_time_stops=not kept or previous.get("cpu_time_stops", False))
        if r["not_checked"]:
            print(f"    {r['not_checked']} mutants were not tested (an interrupted run?): run again without --keep")
        results = store(lambda res: res.__setitem__(module["path"], r))
        print_module(r)
        print(f"    {wall / 60:.1f} min wall, {cpu / 60:.1f} min CPU", flush=True)
    configured = load_modules()
    equivalents = load_equivalents()

    def refresh(res):
        for m in configured:
            if m["path"] in res:
                r = res[m["path"]] = reapply_equivalents(res[m["path"]], equivalents)
                # without the work folder (a fresh clone) the state found where the run was made stands
                found = state_of(m)
                r["measured_state"] = r.get("measured_state", "current") if found == "not measured" else found
                r["state"] = r["measured_state"]
                if r.get("not_checked"):
                    r["state"] = ("" if r["state"] == "current" else r["state"] + "; ") + (
                        f"run interrupted: {r['not_checked']} of the {r['mutants'] + r['not_checked']} mutants "
                        "in scope not tested (the score is that of the mutants tested)")

    results = store(refresh)
    rows = [results[m["path"]] for m in modules if m["path"] in results]
    low = [r["module"] for r in rows if r["score"] < TARGET or r["equivalent_share"] > MAX_EQUIVALENT_SHARE]
    print(f"report: {REPORT.relative_to(ROOT)}" + (f"; below target: {', '.join(low)}" if low else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
