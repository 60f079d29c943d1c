"""Timing and launch helpers shared by the benchmarks, and the Report they fill.

Only rnea's public API and its command line are used, so the benchmarks measure what a
user runs, whatever the package does inside.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def rnea_command(bin_dir: Path | None = None) -> list[str]:
    """The argv prefix that runs the rnea CLI: the script beside this Python, else on PATH,
    else ``python -c`` its entry point."""
    here = Path(bin_dir or Path(sys.executable).parent) / "rnea"
    if here.exists():
        return [str(here)]
    exe = shutil.which("rnea")
    return [exe] if exe else [sys.executable, "-c", "from rnea.cli.main import main; main()"]


RNEA: list[str] = rnea_command()


def rigid_bodies(model):
    """``model`` without its joint terms (a URDF's <dynamics> damping and friction, armature):
    what Pinocchio's rnea computes, for like-for-like timings and agreement figures."""
    import rnea

    d = model.to_dict()
    for link in d["links"]:
        for key in (
            "armature",
            "viscous",
            "coulomb",
            "coulomb_velocity",
            "coulomb_pos",
            "coulomb_neg",
            "offset",
            "transmission",
        ):
            link.pop(key, None)
    return rnea.from_dict(d, model.name)


def best(fn, repeat=3):
    """The shortest wall time of ``repeat`` calls of fn (seconds)."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def best_interleaved(fns: dict, repeat=5) -> dict:
    """{name: shortest wall time (s)} of ``repeat`` rounds calling each of ``fns`` once per
    round, in turn: figures that are compared with each other see the same machine (a
    shared machine's speed drifts over seconds)."""
    times = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t)
    return {k: min(v) for k, v in times.items()}


# Runs a command and reports its wall time and its own peak RSS. Measured from this small
# process: a child forked from the benchmark (which holds a million rows in memory) would
# report the benchmark's RSS as its own peak, since ru_maxrss survives exec.
_LAUNCHER = """
import resource, subprocess, sys, time
t = time.perf_counter()
code = subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL).returncode
wall = time.perf_counter() - t
ru = resource.getrusage(resource.RUSAGE_CHILDREN)
print(f"@@ {wall} {ru.ru_maxrss} {ru.ru_utime + ru.ru_stime}", file=sys.stderr)
sys.exit(code)
"""


class CommandFailed(RuntimeError):
    pass


def run_command(argv, repeat=1, env=None, check=True, cpu=False, cwd=None):
    """(best wall seconds, peak RSS in MB of the last run) of ``argv`` in a subprocess;
    with ``cpu``, also the CPU seconds (user + system) of the fastest run."""
    argv = [str(a) for a in argv]
    runs, rss = [], 0.0
    for _ in range(repeat):
        proc = subprocess.run(
            [sys.executable, "-c", _LAUNCHER, *argv],
            stderr=subprocess.PIPE,
            text=True,
            env=env,
            cwd=cwd,
            check=False,
        )
        lines = proc.stderr.splitlines()
        if not lines or not lines[-1].startswith("@@"):
            raise CommandFailed(f"{' '.join(argv)}: the launcher failed: {proc.stderr[-500:]}")
        wall, kb, secs = lines[-1].split()[1:]
        if check and proc.returncode != 0:
            raise CommandFailed(f"{' '.join(argv)} failed: " + "\n".join(lines[:-1])[-1000:])
        runs.append((float(wall), float(secs)))
        rss = int(kb) / 1024.0
    wall, secs = min(runs)
    return (wall, rss, secs) if cpu else (wall, rss)


def run_cli(args, repeat=1, env=None, check=True, cpu=False, rnea=None, cwd=None):
    """run_command of ``rnea ARGS`` (by default the rnea of this environment)."""
    return run_command((rnea or RNEA) + [str(a) for a in args], repeat, env, check, cpu, cwd)


def run_python(code, repeat=5, python=None):
    """The best wall time of ``python -c CODE`` in a fresh interpreter."""

    def once():
        subprocess.run([python or sys.executable, "-c", code], check=True)

    return best(once, repeat)


def have(module):
    try:
        __import__(module)
        return True
    except ImportError:
        return False


@contextmanager
def scratch(prefix="rnea-bench-"):
    """A temporary directory, removed afterwards."""
    d = Path(tempfile.mkdtemp(prefix=prefix))
    try:
        yield d
    finally:
        shutil.rmtree(d, ignore_errors=True)


def verdict(ok):
    return "yes" if ok else "NO"


class Report:
    """The results table: one row per figure, with its reference, the ratio and the target."""

    def __init__(self):
        self.rows = []
        self.notes = []

    def add(self, target, measured, reference="", ratio="", goal="", ok=None):
        mark = "" if ok is None else verdict(ok)
        self.rows.append((target, measured, reference, ratio, goal, mark))
        print(
            f"  {target}: {measured}"
            + (f"  | ref {reference}" if reference else "")
            + (f"  | {ratio}" if ratio else "")
            + (f"  | target {goal}" if goal else "")
            + (f"  [{mark}]" if mark else ""),
            flush=True,
        )

    def note(self, text):
        self.notes.append(text)
        print(f"  note: {text}", flush=True)

    def markdown(self):
        head = (
            "| figure | rnea | reference | ratio | target | met |\n"
            "| --- | --- | --- | --- | --- | --- |\n"
        )
        body = "".join(
            "| " + " | ".join(str(c).replace("|", "/") for c in r) + " |\n" for r in self.rows
        )
        notes = "".join(f"- {n}\n" for n in self.notes)
        return head + body + ("\n" + notes if notes else "")


def section(title):
    print(f"\n{title}", flush=True)


def env_without(*names, **extra):
    """os.environ without ``names``, plus ``extra``."""
    env = {k: v for k, v in os.environ.items() if k not in names}
    env.update(extra)
    return env
