"""The paper's study with open simulations: the 17 runs of Table 2 in LIGGGHTS, beside Table 3.

    .venv/bin/python benchmarks/bench_study.py [--study outputs/open-study] [--jobs 2] [--np 1]
        [--nice 10] [--dem-args "--bin reduced"] [--update-doc]

Runs, with the real ``opener-cad`` of this environment, the commands of docs/open-study.md
(:data:`COMMANDS`, which tests/test_docs.py holds equal to the page's): ``doe bbd`` (the 17 runs of
Table 2, built with 0.5 mm meshes: the DEM's moving meshes cost half of what the default 0.05 mm ones do), ``doe simulate`` (``dem run`` on every run, by default on its reduced bin, N runs
at a time; resumable: run the script again after an interruption and only the unfinished runs are
simulated), then ``doe fit``, ``doe optimize`` and ``doe plot`` on the open run table. It prints:

- the 17 open Y1 and Y2 beside Table 3's (opener_cad/data/bbd_table3.csv), each run's wall time;
- Pearson's r between the open and the paper's responses;
- the main effects: the mean response at a factor's high level minus that at its low level (D 320 ->
  400 mm, φ 10 -> 20°, β 55 -> 75°), open beside the paper's (+37, +52, +69 N for Y1), and the
  issue's targets (same sign, within a factor of 2; r >= 0.8);
- the optimum of the open model (the paper's goals: Y1 min, Y2 max) beside the paper's (344 mm,
  12.9°, 58.4°), and whether it lies inside the paper's ranges;
- the wall time of the 17 runs (target < 40 min) and the cost of the same study in the paper's full
  bin, in core-hours, from the measured throughput (particle-steps per second per run) and the
  full bin's particle-steps.

If runs are unfinished it says how many, their results so far and the projected time of the rest.
``--update-doc`` writes the figures into docs/open-study.md (between its ``bench_study`` markers)
and the open run table into docs/open-study-results.csv, which tests/test_docs.py reads to check
the page's figures.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import shlex
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "open-study.md"
RESULTS_CSV = ROOT / "docs" / "open-study-results.csv"
TABLE3 = ROOT / "opener_cad" / "data" / "bbd_table3.csv"
GOALS = "--goal Y1_resistance_N=min --goal Y2_stability_pct=max"
#: The study's commands, as docs/open-study.md shows them ({study} is the study folder; the simulate
#: line takes --jobs/--np and the DEM options after '--' from this script's options).
COMMANDS = (
    "opener-cad doe bbd --out {study} --tolerance \"0.5 mm\"",
    "opener-cad doe simulate {study} --jobs {jobs} --np {np}{dem}",
    "opener-cad doe fit {study}/run_table.csv --format json",
    "opener-cad doe optimize {study}/run_table.csv " + GOALS + " --format json",
    "opener-cad doe plot {study}/run_table.csv --out {study}/plots --at optimum " + GOALS + " --force",
)
#: The paper's optimum (its section 4) and ranges (Table 2).
PAPER_OPTIMUM = {"disk_diameter": 344.0, "disk_angle": 12.9, "convergence_angle": 58.4}
RANGES = {"disk_diameter": (320.0, 400.0), "disk_angle": (10.0, 20.0), "convergence_angle": (55.0, 75.0)}
FACTORS = (("disk_diameter", "D", "D_mm", "mm"), ("disk_angle", "φ", "phi_deg", "°"),
           ("convergence_angle", "β", "beta_deg", "°"))
RESPONSES = (("Y1_resistance_N", "Y1", "N"), ("Y2_stability_pct", "Y2", "%"))
TARGET_MINUTES = 40.0
BEGIN, END = "<!-- bench_study: begin (written by benchmarks/bench_study.py --update-doc) -->", \
    "<!-- bench_study: end -->"


def opener_cad() -> list[str]:
    exe = Path(sys.executable).with_name("opener-cad")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "opener_cad.cli"]


def command_lines(study: str, jobs: int, np_: int, dem_args: str) -> list[str]:
    dem = f" -- {dem_args}" if dem_args.strip() else ""
    return [c.format(study=study, jobs=jobs, np=np_, dem=dem) for c in COMMANDS]


def run(line: str, capture: bool = False) -> subprocess.CompletedProcess:
    argv = opener_cad() + shlex.split(line)[1:]
    print(f"$ {line}", flush=True)
    proc = subprocess.run(argv, text=True, stdout=subprocess.PIPE if capture else None)
    if proc.returncode != 0:
        print(f"  (exit {proc.returncode})", flush=True)
    return proc


# ----------------------------------------------------------------------------
# reading the study

def read_table(path: Path) -> list[dict]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def levels_of(row: dict) -> tuple[float, float, float]:
    return tuple(round(float(row[col]), 6) for _, _, col, _ in FACTORS)


def paired_with_table3(open_rows: list[dict], paper_rows: list[dict]) -> list[tuple[dict, dict]]:
    """Each open run with the paper's run of the same levels (the centre points in their order)."""
    left = list(paper_rows)
    pairs = []
    for row in open_rows:
        match = next((p for p in left if levels_of(p) == levels_of(row)), None)
        if match is None:
            raise SystemExit(f"run {row['run']}: levels {levels_of(row)} are not a run of Table 3")
        left.remove(match)
        pairs.append((row, match))
    return pairs


def number(text: str) -> float:
    return float(text) if text not in (None, "") else math.nan


def result_json(study: Path, row: dict) -> dict | None:
    found = sorted((study / row["folder"] / "dem").glob("*/result.json"))
    return json.loads(found[-1].read_text(encoding="utf-8")) if found else None


def pick(data: dict, *names: str):
    """The first of ``names`` found in ``data`` or one level below it (a number or {'value': number})."""
    for scope in [data] + [v for v in data.values() if isinstance(v, dict)]:
        for name in names:
            if name in scope:
                v = scope[name]
                return v.get("value") if isinstance(v, dict) else v
    return None


def run_span(study: Path, rows: list[dict]) -> tuple[float, int] | None:
    """(seconds, runs) from the start of the first finished run to the end of the last, from each
    result.json's time of writing and wall time: the study's wall time as it ran, pauses included."""
    spans = []
    for row in rows:
        found = sorted((study / row["folder"] / "dem").glob("*/result.json"))
        if found:
            end = found[-1].stat().st_mtime
            spans.append((end - json.loads(found[-1].read_text(encoding="utf-8"))["wall_time_s"], end))
    if not spans:
        return None
    return max(e for _, e in spans) - min(s for s, _ in spans), len(spans)


def run_cost(result: dict) -> dict:
    """Wall time, particles, steps and throughput of one run, from its result.json (issue 9's keys)."""
    steps = result.get("steps") or {}
    return {"wall_s": result.get("wall_time_s"), "pass_wall_s": result.get("pass_wall_time_s"),
            "particles": result.get("particles"), "steps": steps.get("total"),
            "motion_steps": steps.get("motion"), "particle_steps": result.get("particle_steps"),
            "rate": result.get("particle_steps_per_s"), "np": result.get("np"),
            "pass_cpu_s": result.get("pass_cpu_time_s"), "load": (result.get("load_average") or {}).get("start"),
            "travel_mm": result.get("travel_mm"), "bin": (result.get("bin") or {}).get("name"),
            "bin_mm": (result.get("bin") or {}).get("size_mm"), "reused_bed": (result.get("bed") or {}).get("reused"),
            "bed_cpu_s": (result.get("bed") or {}).get("made_cpu_s"), "y1_se": result.get("Y1_se_N"),
            "window": result.get("Y1_window_s"), "seed": result.get("seed")}


# ----------------------------------------------------------------------------
# the comparison

def pearson(a, b) -> float:
    import numpy as np

    return float(np.corrcoef(np.asarray(a, float), np.asarray(b, float))[0, 1])


def main_effect(values, levels) -> float:
    """Mean of ``values`` where the factor is at its highest level minus where it is at its lowest."""
    import numpy as np

    v, x = np.asarray(values, float), np.asarray(levels, float)
    return float(v[x == x.max()].mean() - v[x == x.min()].mean())


def comparison(pairs: list[tuple[dict, dict]]) -> dict:
    out = {"responses": {}}
    for key, short, unit in RESPONSES:
        mine = [number(o[key]) for o, _ in pairs]
        paper = [number(p[key]) for _, p in pairs]
        effects = {}
        for fkey, sym, col, _ in FACTORS:
            x = [float(o[col]) for o, _ in pairs]
            effects[sym] = (main_effect(mine, x), main_effect(paper, x))
        out["responses"][key] = {"open": mine, "paper": paper, "r": pearson(mine, paper), "effects": effects,
                                 "range_open": (min(mine), max(mine)), "range_paper": (min(paper), max(paper))}
    return out


def y1_targets(cmp: dict) -> list[tuple[str, bool, str]]:
    """The issue's targets for Y1: (what, met, the figure)."""
    y1 = cmp["responses"]["Y1_resistance_N"]
    out = []
    for sym, (mine, paper) in y1["effects"].items():
        same_sign = mine * paper > 0
        ratio = mine / paper if paper else math.nan
        within = same_sign and 0.5 <= ratio <= 2.0
        out.append((f"main effect of {sym} on Y1: sign as Table 3's and within a factor of 2", within,
                    f"{mine:+.1f} N against {paper:+.1f} N (ratio {ratio:.2f})"))
    out.append(("Pearson r of the 17 Y1 with Table 3's >= 0.8", y1["r"] >= 0.8, f"r = {y1['r']:.2f}"))
    return out


# ----------------------------------------------------------------------------
# the report

def window_text(c: dict | None) -> str:
    """The steady window of Y1 (s), as the run's result.json gives it."""
    return f"{c['window'][0]:.3f}–{c['window'][1]:.3f}" if c and c.get("window") else "–"


def fmt(v: float, digits: int = 1) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def report(study: Path, args, open_rows, pairs, costs, fits, opt, simulate_wall) -> str:
    lines = []
    done = [o for o, _ in pairs if o["Y1_resistance_N"] not in ("", None)]
    n = len(pairs)
    lines.append(f"Study `{args.study}`: {len(done)} of {n} runs simulated; `doe simulate --jobs {args.jobs} "
                 f"--np {args.np}`" + (f" with the DEM options `{args.dem_args}`" if args.dem_args else "")
                 + f", under `nice -n {args.nice}` on {os.cpu_count()} cores shared with other work.")
    lines.append("")
    lines.append("| run | D (mm) | φ (°) | β (°) | Y1 open (N) | Y1 Table 3 (N) | Y2 open (%) | Y2 Table 3 (%) "
                 "| Y1's SE (N) | Y1's window (s) | bed's seed | wall (s) |")
    lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for (o, p), c in zip(pairs, costs):
        lines.append(f"| {o['run']} | {float(o['D_mm']):g} | {float(o['phi_deg']):g} | {float(o['beta_deg']):g} "
                     f"| {fmt(number(o['Y1_resistance_N']))} | {fmt(number(p['Y1_resistance_N']))} "
                     f"| {fmt(number(o['Y2_stability_pct']), 2)} | {fmt(number(p['Y2_stability_pct']), 2)} "
                     f"| {fmt(c['y1_se']) if c else '–'} "
                     f"| {window_text(c)} "
                     f"| {c['seed'] if c and c.get('seed') else '–'} "
                     f"| {fmt(c['wall_s'], 0) if c else '–'} |")
    lines.append("")
    walls = [c["wall_s"] for c in costs if c and c["wall_s"] is not None]
    if walls:
        total = sum(walls)
        lines.append(f"Wall time of the runs, each its own (result.json): {total / 60:.1f} min summed over "
                     f"{len(walls)} runs (mean {total / len(walls):.0f} s, range {min(walls):.0f}–{max(walls):.0f} s); "
                     f"target for the 17: under {TARGET_MINUTES:.0f} min of the study's wall time (below).")
        if len(walls) < n:
            rest = (n - len(walls)) * total / len(walls)
            lines.append(f"Projected for the {n - len(walls)} unfinished runs: {rest / 60:.0f} min more at the "
                         f"mean so far ({(total + rest) / 60:.0f} min for all {n}).")

    span = run_span(study, open_rows)
    if span is not None:
        seconds, count = span
        lines.append(f"Wall time of the study as it ran ({args.jobs} run(s) at a time): {seconds / 60:.1f} min from "
                     f"the start of the first of its {count} finished runs to the end of the last" +
                     (f"; projected for all {n}: {seconds / 60 * n / count:.0f} min" if count < n else
                      f": target of 40 min {'met' if seconds / 60 < TARGET_MINUTES else 'missed'}") + ".")
    if simulate_wall is not None:
        lines.append(f"This call of `doe simulate` took {simulate_wall / 60:.1f} min of wall time.")
    lines.append("")
    lines += cost_lines(costs)
    if len(done) < n:
        lines.append("")
        lines.append(f"Not every run is simulated: the comparison with Table 3 needs all {n} (the main effects "
                     "compare balanced halves of the design); run the script again to resume.")
        finished = [(o, p) for o, p in pairs if o["Y1_resistance_N"] not in ("", None)]
        if len(finished) >= 3:
            rs = ", ".join(f"{short} r = {pearson([number(o[key]) for o, _ in finished], [number(p[key]) for _, p in finished]):.2f}"
                           for key, short, _ in RESPONSES)
            lines.append(f"Partial, over the {len(finished)} finished runs only (not the issue's figure): {rs}.")
        return "\n".join(lines) + "\n"
    cmp = comparison(pairs)
    lines.append("")
    lines += replicate_lines(pairs, costs, fits)
    lines.append("")
    lines.append("| | open | Table 3 |")
    lines.append("|---|---|---|")
    for key, short, unit in RESPONSES:
        r = cmp["responses"][key]
        lines.append(f"| {short} range ({unit}) | {r['range_open'][0]:.1f}–{r['range_open'][1]:.1f} | "
                     f"{r['range_paper'][0]:.1f}–{r['range_paper'][1]:.1f} |")
        for sym, (mine, paper) in r["effects"].items():
            lines.append(f"| {short}: main effect of {sym} ({unit}) | {mine:+.1f} | {paper:+.1f} |")
        lines.append(f"| {short}: Pearson r, open against Table 3 | {r['r']:.2f} | |")
    lines.append("")
    lines.append("Targets of the issue (Y1; Y2 is reported as it came out):")
    lines.append("")
    for what, met, figure in y1_targets(cmp):
        lines.append(f"- {what}: {'met' if met else 'MISSED'}: {figure}")
    if opt is not None:
        c = opt["chosen"]
        f = c["factors"]
        inside = all(RANGES[k][0] <= f[k]["value"] <= RANGES[k][1] for k in RANGES)
        lines.append(f"- optimum of the open model inside the paper's ranges: {'met' if inside else 'MISSED'}: "
                     f"D {f['disk_diameter']['value']:.1f} mm, φ {f['disk_angle']['value']:.2f}°, "
                     f"β {f['convergence_angle']['value']:.2f}° (desirability {c['desirability']:.3f}; predicted "
                     f"Y1 {c['predictions']['Y1_resistance_N']:.1f} N, Y2 {c['predictions']['Y2_stability_pct']:.2f} %)"
                     f" against the paper's D {PAPER_OPTIMUM['disk_diameter']:g} mm, φ {PAPER_OPTIMUM['disk_angle']:g}°, "
                     f"β {PAPER_OPTIMUM['convergence_angle']:g}°")
    if fits is not None:
        lines.append("")
        for fit in fits["fits"]:
            s = fit["fit_statistics"]
            model = next(a for a in fit["anova"] if a["source"] == "Model")
            lines.append(f"- open model of {fit['response']}: R² {s['r2']:.3f}, adjusted {s['adjusted_r2']:.3f}, "
                         f"predicted {s['predicted_r2']:.3f}, model p = {model['p_value']:.3g}; "
                         f"{fit['coded_equation']}")
    return "\n".join(lines) + "\n"


def replicate_lines(pairs, costs, fits) -> list[str]:
    """The repeated point (the centre): its Y1 on each bed, mean, sd and CV, open and Table 3's; the
    lack-of-fit test of the open Y1 model against that pure error."""
    import statistics

    groups: dict = {}
    for (o, p), c in zip(pairs, costs):
        groups.setdefault(levels_of(o), []).append((o, p, c))
    out = []
    for levels, members in groups.items():
        if len(members) < 2:
            continue
        mine = [number(o["Y1_resistance_N"]) for o, _, _ in members]
        paper = [number(p["Y1_resistance_N"]) for _, p, _ in members]
        seeds = sorted({c["seed"] for _, _, c in members if c and c.get("seed")})

        def spread(v):
            m, s = statistics.mean(v), statistics.stdev(v)
            return f"mean {m:.1f} N, sd {s:.1f} N, CV {100 * s / m:.1f} %"

        out.append(f"The repeated point D {levels[0]:g} mm, φ {levels[1]:g}°, β {levels[2]:g}° (runs "
                   f"{', '.join(o['run'] for o, _, _ in members)}), on {len(seeds)} bed(s) (seeds "
                   f"{', '.join(map(str, seeds))}): Y1 {', '.join(f'{v:.1f}' for v in mine)} N, {spread(mine)}; "
                   f"Table 3's: {spread(paper)}; the calibration's target is Table 3's mean, 391.2 N.")
    if fits is not None:
        fit = next(f for f in fits["fits"] if f["response"] == "Y1_resistance_N")
        lof = next((a for a in fit["anova"] if a["source"] == "Lack of Fit"), None)
        if lof is not None and lof.get("p_value") is not None:
            out.append(f"Lack of fit of the open Y1 model against the replicates' pure error: p = {lof['p_value']:.3f}"
                       + (" (not significant at 0.05)" if lof["p_value"] > 0.05 else " (significant at 0.05)") + ".")
    return out


def cost_lines(costs: list[dict | None]) -> list[str]:
    """The measured throughput, and the cost of the same study in the paper's full bin in core-hours."""
    known = [c for c in costs if c and c["rate"] and c["particles"] and c["steps"] and c["bin_mm"]]
    if not known:
        return ["(no run reports its particles, steps and particle-steps per second: no cost estimate)"]
    from opener_cad.dem.soilbin import BINS

    def mean(key):
        return sum(c[key] for c in known) / len(known)

    rate, particles, steps, motion, travel = (mean(k) for k in ("rate", "particles", "steps", "motion_steps",
                                                                  "travel_mm"))
    np_ = known[0]["np"] or 1
    length, width, depth = known[0]["bin_mm"]
    full = BINS["full"]
    # The particles scale with the bin's volume; the steps of the motion with the distance travelled, which
    # grows by the difference of the bins' lengths (the pass runs until the front is near the far wall);
    # the steps of relaxing and stopping stay.
    p_full = particles * (full.length_mm * full.width_mm * full.depth_mm) / (length * width * depth)
    travel_full = travel + full.length_mm - length
    s_full = steps - motion + motion * travel_full / travel
    per_run_s = p_full * s_full / rate
    core_h = 17 * per_run_s * np_ / 3600
    lines = [f"Throughput of the passes: {rate / 1e6:.2f} M particle-steps/s of wall time per run on {np_} MPI "
             f"process(es) (mean of {len(known)} runs in the {length:g} × {width:g} × {depth:g} mm bin: {particles:.0f} "
             f"particles, {steps:.0f} steps, {travel:.0f} mm of travel each), on a machine whose load average was "
             f"{min(c['load'][0] for c in known if c['load']):.1f}–{max(c['load'][0] for c in known if c['load']):.1f} "
             "when the runs started (2 cores: the runs got a fraction of a core)."]
    cpu = [c for c in known if c["pass_cpu_s"]]
    if cpu:
        # CPU time does not depend on how the cores were shared: the cost per core-second
        rate_cpu = sum(c["particle_steps"] / c["pass_cpu_s"] for c in cpu) / len(cpu)
        pass_cpu = sum(c["pass_cpu_s"] for c in cpu) / len(cpu)
        core_h_cpu = 17 * p_full * s_full / rate_cpu / 3600
        beds = [c["bed_cpu_s"] for c in known if c["reused_bed"] is False and c["bed_cpu_s"]]
        seeds = {c["seed"] for c in known if c.get("seed")}
        bed = (f" ({min(beds):.0f}–{max(beds):.0f} s of CPU each here)" if len(beds) > 1 else
               f" ({beds[0]:.0f} s of CPU here)" if beds else "")
        n_beds = f"{len(seeds)} beds" if len(seeds) > 1 else "one bed"
        lines.append(f"Per CPU second the passes did {rate_cpu / 1e6:.2f} M particle-steps (mean pass: {pass_cpu:.0f} s "
                     f"of CPU): on 2 free cores, 2 runs at a time, the 17 passes of this bin take about "
                     f"{17 * pass_cpu / 2 / 60:.0f} min, plus {n_beds}{bed}. The paper's full bin ({full.text}) holds about "
                     f"{p_full:.0f} particles (× the volume) and needs about {s_full:.0f} steps ({travel_full:.0f} mm of "
                     f"travel): **{core_h_cpu:.1f} core-hours** for its 17 passes at this rate per core "
                     f"({p_full * s_full / rate_cpu / 60:.0f} min of one core per run), plus {n_beds}; at the wall-time "
                     f"throughput measured here, {core_h:.0f} core-hours.")
    else:
        lines.append(f"The paper's full bin ({full.text}): about {p_full:.0f} particles and {s_full:.0f} steps per run, "
                     f"{core_h:.1f} core-hours for the 17 passes at the wall-time throughput measured here.")
    return lines


def update_doc(text: str, study: Path) -> None:
    doc = DOC.read_text(encoding="utf-8")
    if BEGIN not in doc or END not in doc:
        raise SystemExit(f"{DOC}: no bench_study markers")
    head, rest = doc.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    DOC.write_text(head + BEGIN + "\n\n" + text + "\n" + END + tail, encoding="utf-8")
    rows = read_table(study / "run_table.csv")
    costs = [run_cost(r) if (r := result_json(study, row)) else None for row in rows]
    with open(RESULTS_CSV, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(["run", "D_mm", "phi_deg", "beta_deg", "Y1_resistance_N", "Y2_stability_pct", "wall_s",
                    "particles", "steps", "particle_steps_per_s"])
        for row, c in zip(rows, costs):
            w.writerow([row["run"], row["D_mm"], row["phi_deg"], row["beta_deg"], row["Y1_resistance_N"],
                        row["Y2_stability_pct"]] + ([c["wall_s"], c["particles"], c["steps"], c["rate"]] if c
                                                    else ["", "", "", ""]))
    print(f"wrote {DOC.relative_to(ROOT)} and {RESULTS_CSV.relative_to(ROOT)}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", default="outputs/open-study", help="study folder [default outputs/open-study]")
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time [default 2]")
    ap.add_argument("--np", type=int, default=1, help="MPI processes per run [default 1]")
    ap.add_argument("--nice", type=int, default=0, help="run everything at this niceness (the DEM too)")
    ap.add_argument("--dem-args", default="", help="options for every 'dem run', e.g. '--bin tiny'")
    ap.add_argument("--simulate-args", default="", help="more options of 'doe simulate' (e.g. --runs 1-4)")
    ap.add_argument("--report-only", action="store_true", help="simulate nothing: report the study as it is")
    ap.add_argument("--update-doc", action="store_true", help="write the figures into docs/open-study.md")
    args = ap.parse_args()
    if args.nice:
        os.nice(args.nice)
    study = Path(args.study)
    lines = command_lines(args.study, args.jobs, args.np, args.dem_args)
    if args.simulate_args:
        head, sep, tail = lines[1].partition(" -- ")
        lines[1] = f"{head} {args.simulate_args}{sep}{tail}"
    simulate_wall = None
    if not args.report_only:
        if run(lines[0]).returncode != 0:
            raise SystemExit("doe bbd failed")
        t = time.perf_counter()
        sim = run(lines[1])
        simulate_wall = time.perf_counter() - t
        if sim.returncode not in (0, 1):
            raise SystemExit(f"doe simulate: exit {sim.returncode}")
    open_rows = read_table(study / "run_table.csv")
    pairs = paired_with_table3(open_rows, read_table(TABLE3))
    costs = [run_cost(r) if (r := result_json(study, row)) else None for row in open_rows]
    complete = all(o["Y1_resistance_N"] not in ("", None) for o in open_rows)
    fits = opt = None
    if complete:
        fit = run(lines[2], capture=True)
        fits = json.loads(fit.stdout) if fit.returncode == 0 else None
        o = run(lines[3], capture=True)
        opt = json.loads(o.stdout) if o.returncode == 0 else None
        run(lines[4])
    text = report(study, args, open_rows, pairs, costs, fits, opt, simulate_wall)
    print()
    print(text)
    if args.update_doc:
        update_doc(text, study)


if __name__ == "__main__":
    main()
