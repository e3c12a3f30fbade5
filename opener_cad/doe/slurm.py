"""A study on a Slurm cluster: a job-array script, its submission, and the collect job after it.

:func:`array_script` is the text of an sbatch script with one array task per unfinished run:
the array index is the run's number (column ``run`` of the run table), each task asks for
``--ntasks`` MPI processes (and ``--cpus-per-task``) and runs the per-run command (by default
``opener-cad dem run STUDY/run_NN --np $SLURM_NTASKS ...``) with the chosen MPI launcher in
``OPENER_CAD_MPI_LAUNCHER``; its output goes to ``STUDY/logs/run_NN.slurm-<job>.out``.
:func:`collect_script` is a one-task job, submitted with ``--dependency=afterany:<array job>``,
that runs ``opener-cad doe collect STUDY``: when the last task ends (finished or failed) the
results land in the run table without anyone doing anything.

The launcher (docs/cluster.md): ``srun`` (a real cluster's way, with the site's PMI),
``mpirun`` (``mpirun -np $SLURM_NTASKS``, with ``--allow-run-as-root`` when the job runs as
root: what works with Debian's OpenMPI on a one-node cluster, where ``srun liggghts`` stops with
"OPAL ERROR: Unreachable"), or a command line of one's own (``{np}`` is the task count).

Every submission is recorded in ``STUDY/slurm/jobs.json``; runs whose array tasks are still
queued or running (``squeue``) are not submitted again. Text only here, except
:func:`write_scripts`, :func:`submit` and :func:`live_runs`, which write the scripts, call
``sbatch`` and ``squeue``. Nothing prints.
"""

from __future__ import annotations

import json
import re
import shlex
import string
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

from .collect import RESULT_FILE, Study, StudyRun, format_runs
from .errors import DoeError, SchedulerError
from .simulate import LOG_FOLDER, RunCommand, bed_seeds, opener_cad_argv, template_fields

SLURM_FOLDER = "slurm"
ARRAY_SCRIPT = "array.sh"
COLLECT_SCRIPT = "collect.sh"
JOBS_FILE = "jobs.json"
LAUNCHER_ENV = "OPENER_CAD_MPI_LAUNCHER"
#: The launchers by name; anything else is a command line of one's own.
LAUNCHERS = ("srun", "mpirun")
#: Time asked for the collect job (it reads a few JSON files).
COLLECT_TIME = "00:10:00"
#: What a path may hold to go into an #SBATCH line unquoted (sbatch splits those lines on spaces).
_SBATCH_SAFE = re.compile(r"[A-Za-z0-9_./+,:@=~-]+")
#: Shell variables of the array task that the placeholders stand for.
_TASK_VARS = {"run_dir": "run_dir", "run": "run", "study": "study", "np": "np", "run_id": "run_id",
              "seed": "seed"}


@dataclass(frozen=True)
class SlurmOptions:
    """What each array task asks Slurm for, and how it starts MPI."""

    ntasks: int = 1  # MPI processes per run (--ntasks of each array task)
    cpus_per_task: int = 1
    max_parallel: int | None = None  # at most this many runs at once (--array=...%K)
    time: str | None = None  # --time of each task, Slurm's syntax (e.g. 2:00:00)
    partition: str | None = None
    account: str | None = None
    job_name: str | None = None  # default: opener-cad-<study folder's name>
    launcher: str = "srun"
    sbatch_options: tuple[str, ...] = field(default_factory=tuple)  # more '#SBATCH' options, verbatim

    def __post_init__(self):
        for name, option in (("ntasks", "--np"), ("cpus_per_task", "--cpus-per-task")):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise DoeError(f"{option} {v}: at least 1 (the {name.replace('_', '-')} of each array task)")
        if self.max_parallel is not None and (isinstance(self.max_parallel, bool)
                                              or not isinstance(self.max_parallel, int) or self.max_parallel < 1):
            raise DoeError(f"--jobs {self.max_parallel}: at least 1 run at a time")
        if self.time is not None:
            object.__setattr__(self, "time", slurm_time(self.time))
        for name in ("partition", "account", "job_name"):
            v = getattr(self, name)
            if v is not None and not re.fullmatch(r"[A-Za-z0-9_.:,+=@-]+", v):
                raise DoeError(f"--{name.replace('_', '-')} {v!r}: letters, digits and _ . : , + = @ - only")
        for opt in self.sbatch_options:
            if not opt.startswith("-") or "\n" in opt or "\r" in opt:
                raise DoeError(f"--sbatch-option {opt!r}: one sbatch option, such as --mem=4G or "
                               "--qos=normal")
        if "\n" in self.launcher or not self.launcher.strip():
            raise DoeError(f"--launcher {self.launcher!r}: srun, mpirun or a command line such as "
                           "'srun --mpi=pmix'")
        if self.launcher not in LAUNCHERS:
            try:
                shlex.split(self.launcher)
            except ValueError as exc:
                raise DoeError(f"--launcher {self.launcher!r}: {exc}") from None
            if any(n != "np" for n in template_fields(self.launcher, "--launcher")):
                raise DoeError(f"--launcher {self.launcher!r}: {{np}} is the only placeholder it may hold")


#: Slurm's own ways of writing a time limit: minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS.
_SLURM_TIME = re.compile(r"\d+(:\d{1,2}){0,2}|\d+-\d{1,2}(:\d{1,2}){0,2}")


def slurm_time(text: str) -> str:
    """A time limit for ``#SBATCH --time``: a duration with its unit (``"90 min"``, ``"2 h"``), rounded up
    to whole minutes and written H:MM:00, or Slurm's own syntax (``2:00:00``, ``1-12``) as it is."""
    import math

    from ..errors import ParameterError
    from ..units import parse_quantity

    text = str(text).strip()
    if _SLURM_TIME.fullmatch(text):
        return text
    allowed = "a duration with its unit such as '90 min' or '2 h', or Slurm's H:MM:SS"
    if not re.fullmatch(r"[A-Za-z0-9 .+-]+", text) or re.fullmatch(r"[0-9.eE+-]+", text):
        raise DoeError(f"--time {text!r}: {allowed}")
    try:
        seconds = parse_quantity(text, "time", "--time")
    except ParameterError as exc:
        raise DoeError(f"--time {text!r}: {exc.allowed}") from None
    if not seconds > 0:
        raise DoeError(f"--time {text!r}: {allowed}, above 0")
    minutes = math.ceil(seconds / 60 - 1e-9)
    return f"{minutes // 60}:{minutes % 60:02d}:00"


def array_spec(numbers: Sequence[int], max_parallel: int | None = None) -> str:
    """Slurm's ``--array`` value: ``1-3,5`` and ``%K`` for at most K tasks at once."""
    if not numbers:
        raise DoeError("no runs to submit")
    return format_runs(numbers) + (f"%{max_parallel}" if max_parallel else "")


def _bash_word(word: str, variables: dict[str, str]) -> str:
    """A template word as one bash word, the placeholders as the task's shell variables."""
    parts = list(string.Formatter().parse(word))
    if all(name is None for _, name, _, _ in parts):
        return shlex.quote(word.replace("{{", "{").replace("}}", "}"))
    out = []
    for literal, name, _, _ in parts:
        out.append(re.sub(r'([\\"$`])', r"\\\1", literal))
        if name is not None:
            out.append("${" + variables[name] + "}")
    return '"' + "".join(out) + '"'


def _check_study_path(study: Study) -> str:
    path = str(study.path)
    if not _SBATCH_SAFE.fullmatch(path):
        raise DoeError(f"{path}: a Slurm study's path may hold letters, digits and _ . / + , : @ = ~ - "
                       "only (it goes into #SBATCH lines and Slurm's file patterns); move the study")
    return path


def _header_lines(options: SlurmOptions, job_name: str) -> list[str]:
    lines = [f"#SBATCH --job-name={job_name}"]
    if options.partition:
        lines.append(f"#SBATCH --partition={options.partition}")
    if options.account:
        lines.append(f"#SBATCH --account={options.account}")
    return lines


def default_job_name(study: Study) -> str:
    name = re.sub(r"[^A-Za-z0-9_.-]", "_", study.path.name) or "study"
    return f"opener-cad-{name}"


def _launcher_lines(launcher: str) -> list[str]:
    if launcher == "srun":
        return ['# srun starts the MPI processes of this task (its --ntasks) with the site\'s PMI',
                f"export {LAUNCHER_ENV}=srun"]
    if launcher == "mpirun":
        return ['# mpirun (OpenMPI) inside the allocation; as root it needs --allow-run-as-root',
                'if [ "$(id -u)" = 0 ]; then',
                f'    export {LAUNCHER_ENV}="mpirun --allow-run-as-root -np ${{np}}"',
                "else",
                f'    export {LAUNCHER_ENV}="mpirun -np ${{np}}"',
                "fi"]
    return ["# the launcher given with --launcher ({np} is this task's MPI process count)",
            f"export {LAUNCHER_ENV}={_bash_word(launcher, {'np': 'np'})}"]


def array_script(study: Study, runs: Sequence[StudyRun], command: RunCommand, options: SlurmOptions,
                 run_id: str | None = None, workdir: Path | None = None,
                 seeds: Mapping[int, int] | None = None) -> str:
    """The sbatch script: one array task per run in ``runs`` (the array index is the run number);
    ``seeds`` (run number -> the seed of its bed, default :func:`~.simulate.bed_seeds`) fills ``{seed}``.

    Each task works in ``workdir`` (default: the current folder, where ``doe simulate`` was
    called), so relative paths among the DEM options mean what they meant there.
    """
    path = _check_study_path(study)
    seeds = bed_seeds(study) if seeds is None else seeds
    workdir = Path.cwd() if workdir is None else Path(workdir)
    if not runs:
        raise DoeError("no runs to submit")
    job_name = options.job_name or default_job_name(study)
    numbers = [r.number for r in runs]
    result = f"$run_dir/dem/{run_id}/{RESULT_FILE}" if run_id else f"$run_dir/dem/*/{RESULT_FILE}"
    cmd = " ".join(_bash_word(w, _TASK_VARS) for w in command.words)
    lines = [
        "#!/bin/bash",
        "# Written by opener-cad doe simulate --executor slurm: one array task per unfinished run of",
        f"#   {path}",
        "# The array index is the run number (column 'run' of run_table.csv). Each task runs the",
        "# per-run command below, which publishes run_NN/dem/<run-id>/result.json; collect.sh, submitted",
        "# after this job (--dependency=afterany), fills the run table from those results.",
        *_header_lines(options, job_name),
        f"#SBATCH --array={array_spec(numbers, options.max_parallel)}",
        f"#SBATCH --ntasks={options.ntasks}",
        f"#SBATCH --cpus-per-task={options.cpus_per_task}",
    ]
    if options.time:
        lines.append(f"#SBATCH --time={options.time}")
    lines += [f"#SBATCH {opt}" for opt in options.sbatch_options]
    lines += [
        f"#SBATCH --output={path}/{LOG_FOLDER}/run_%2a.slurm-%A.out",
        "set -euo pipefail",
        "",
        "# relative paths in the command are relative to where the study was submitted from",
        f"cd {shlex.quote(str(workdir))}",
        f"study={shlex.quote(path)}",
        'case "${SLURM_ARRAY_TASK_ID:?this script runs as a Slurm array task: submit it with sbatch}" in',
    ]
    lines += [f"    {r.number}) run={shlex.quote(r.folder)} seed={seeds.get(r.number, '')} ;;" for r in runs]
    lines += [
        '    *) echo "opener-cad: error: array index $SLURM_ARRAY_TASK_ID is no run of this script" >&2; exit 2 ;;',
        "esac",
        'run_dir="$study/$run"',
        f'np="${{SLURM_NTASKS:-{options.ntasks}}}"',
        f"run_id={shlex.quote(run_id or '')}",
        "",
        "# finished meanwhile (a result.json is published atomically): nothing to do",
        f'if compgen -G "{result}" >/dev/null; then',
        '    echo "$run: finished already"',
        "    exit 0",
        "fi",
        "",
        *_launcher_lines(options.launcher),
        f'echo "$run: job ${{SLURM_ARRAY_JOB_ID:-?}} task $SLURM_ARRAY_TASK_ID on $(hostname),'
        f' $np MPI process(es), launcher: ${LAUNCHER_ENV}"',
        f"exec {cmd}",
        "",
    ]
    return "\n".join(lines)


def collect_command(study: Study, run_id: str | None = None) -> list[str]:
    return opener_cad_argv() + ["doe", "collect", str(study.path)] + (["--run-id", run_id] if run_id else [])


def collect_script(study: Study, options: SlurmOptions, run_id: str | None = None) -> str:
    """A one-task job that fills the run table; submitted to start after the array job."""
    path = _check_study_path(study)
    job_name = (options.job_name or default_job_name(study)) + "-collect"
    lines = [
        "#!/bin/bash",
        "# Written by opener-cad doe simulate --executor slurm: fills the run table of",
        f"#   {path}",
        "# from the runs' result.json, once the array job has ended (--dependency=afterany).",
        *_header_lines(options, job_name),
        "#SBATCH --ntasks=1",
        f"#SBATCH --time={COLLECT_TIME}",
        f"#SBATCH --output={path}/{LOG_FOLDER}/collect.slurm-%j.out",
        "set -euo pipefail",
        "exec " + shlex.join(collect_command(study, run_id)),
        "",
    ]
    return "\n".join(lines)


@dataclass(frozen=True)
class Scripts:
    array: Path
    collect: Path


def write_scripts(study: Study, runs: Sequence[StudyRun], command: RunCommand, options: SlurmOptions,
                  run_id: str | None = None, workdir: Path | None = None,
                  seeds: Mapping[int, int] | None = None) -> Scripts:
    """Write ``STUDY/slurm/array.sh`` and ``collect.sh`` (atomically) and the logs folder."""
    from ..exporters.study_files import write_scripts as write_executables

    texts = {ARRAY_SCRIPT: array_script(study, runs, command, options, run_id, workdir, seeds),
             COLLECT_SCRIPT: collect_script(study, options, run_id)}
    folder = study.path / SLURM_FOLDER
    write_executables(folder, texts, folders=[study.path / LOG_FOLDER])  # sbatch does not make --output's folder
    return Scripts(folder / ARRAY_SCRIPT, folder / COLLECT_SCRIPT)


def submit_commands(scripts: Scripts) -> list[str]:
    """The two commands that submit the scripts by hand (what ``submit`` does)."""
    return [f"jid=$(sbatch --parsable {shlex.quote(str(scripts.array))})",
            f"sbatch --dependency=afterany:${{jid%%;*}} {shlex.quote(str(scripts.collect))}"]


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    try:
        return subprocess.run(argv, cwd=cwd, capture_output=True, text=True, timeout=120)
    except FileNotFoundError:
        raise SchedulerError(f"{argv[0]} not found: run this on a Slurm login node, or pass --no-submit "
                             "to write the scripts only") from None
    except subprocess.TimeoutExpired:
        raise SchedulerError(f"{argv[0]} did not answer within 120 s (is slurmctld up?)") from None


def _sbatch(args: list[str], cwd: Path) -> str:
    proc = _run(["sbatch", "--parsable", *args], cwd)
    text = proc.stdout.strip().splitlines()
    job = text[0].split(";")[0].strip() if text else ""
    if proc.returncode != 0 or not job.isdigit():
        why = (proc.stderr.strip().splitlines() or proc.stdout.strip().splitlines() or [f"exit {proc.returncode}"])
        raise SchedulerError(f"sbatch {' '.join(args)}: {why[-1]}")
    return job


@dataclass(frozen=True)
class Submission:
    array_job: str
    collect_job: str
    runs: tuple[int, ...]


def submit(study: Study, scripts: Scripts, runs: Sequence[StudyRun]) -> Submission:
    """``sbatch`` the array, then the collect job after it; recorded in ``slurm/jobs.json``.

    If the collect job is refused, the array job is cancelled again (its results would not
    reach the run table) and the error raised.
    """
    array_job = _sbatch([str(scripts.array)], study.path)
    try:
        collect_job = _sbatch([f"--dependency=afterany:{array_job}", str(scripts.collect)], study.path)
    except SchedulerError:
        _run(["scancel", array_job], study.path)
        raise
    sub = Submission(array_job, collect_job, tuple(r.number for r in runs))
    _record(study, sub)
    return sub


def _jobs_path(study: Study) -> Path:
    return study.path / SLURM_FOLDER / JOBS_FILE


def recorded_jobs(study: Study) -> list[dict]:
    try:
        data = json.loads(_jobs_path(study).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    jobs = data.get("jobs") if isinstance(data, dict) else None
    return [j for j in jobs if isinstance(j, dict)] if isinstance(jobs, list) else []


def _record(study: Study, sub: Submission) -> None:
    from ..exporters.atomic import write_text_atomic

    jobs = recorded_jobs(study) + [{"array_job": sub.array_job, "collect_job": sub.collect_job,
                                    "runs": list(sub.runs)}]
    write_text_atomic(_jobs_path(study), json.dumps({"jobs": jobs}, indent=2) + "\n")


def live_runs(study: Study) -> dict[int, str]:
    """Runs whose array task of a recorded job is still queued or running: run -> job id.

    Without ``squeue`` (not on a cluster) or for jobs Slurm has forgotten: none.
    """
    live: dict[int, str] = {}
    for job in recorded_jobs(study):
        job_id = str(job.get("array_job", ""))
        if not job_id.isdigit():
            continue
        try:
            proc = subprocess.run(["squeue", "-h", "-r", "-j", job_id, "-t", "PD,CF,R,S,CG", "-o", "%K"],
                                  capture_output=True, text=True, timeout=60)
        except (FileNotFoundError, subprocess.TimeoutExpired):
            return live
        if proc.returncode != 0:
            continue
        for line in proc.stdout.split():
            if line.strip().isdigit():
                live[int(line)] = job_id
    return live
