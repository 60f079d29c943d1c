"""First-use targets: a fresh install's first run of each command is no slower than its
second (with and without a compiler on PATH), running every command leaves no new file in
the package or the cache directories, and the time ``pip install`` takes.

With ``--fresh-venv`` the repository is installed (non-editable) into a new venv that sees
the system's site packages: ``pip install --no-deps --no-build-isolation``, timed. Without
it the benchmark's own installation is used, with an empty ``$XDG_CACHE_HOME``: a first run
of a new user, not of a new install.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from . import data
from .common import ROOT, CommandFailed, rnea_command, run_cli, scratch, section

RATIO = 1.2
INSTALL_TARGET = 180.0
# The compiler drivers hidden from PATH in the no-compiler runs (versioned and
# target-prefixed names included, e.g. gcc-12, x86_64-linux-gnu-g++).
COMPILER = re.compile(r"(^|-)(cc|c89|c99|c\+\+|gcc|g\+\+|clang|clang\+\+|cpp|tcc)(-[0-9.]+)?$")


@dataclass
class Install:
    label: str
    python: Path
    rnea: list
    package_dir: Path
    venv: Path | None = None
    temp: list = field(default_factory=list)

    def close(self):
        for d in self.temp:
            shutil.rmtree(d, ignore_errors=True)


def _package_dir(python: Path, env=None) -> Path:
    code = "import rnea, os; print(os.path.dirname(rnea.__file__))"
    out = subprocess.run(
        [str(python), "-c", code], capture_output=True, text=True, check=True, cwd="/", env=env
    )
    return Path(out.stdout.strip())


def current_install() -> Install:
    python = Path(sys.executable)
    return Install("this environment", python, rnea_command(), _package_dir(python))


def fresh_install(rep, label, isolated=False) -> Install | None:
    """A new venv (system site packages) with the repository installed non-editable; the
    install's wall time is reported against the target."""
    venv = Path(tempfile.mkdtemp(prefix="rnea-venv-"))
    inst = Install(
        label, venv / "bin" / "python", [str(venv / "bin" / "rnea")], Path(), venv, [venv]
    )
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    how = "pip install --no-deps ." if isolated else "pip install --no-deps --no-build-isolation ."
    argv = [
        str(inst.python),
        "-m",
        "pip",
        "install",
        "-q",
        "--no-deps",
        "--no-cache-dir",
        "--no-warn-script-location",
        "--disable-pip-version-check",
    ]
    if not isolated:
        argv.append("--no-build-isolation")
    t = time.perf_counter()
    proc = subprocess.run([*argv, str(ROOT)], capture_output=True, text=True, check=False)
    secs = time.perf_counter() - t
    if proc.returncode != 0:
        rep.add(f"{how} ({label})", "failed", "", "", f"< {INSTALL_TARGET:.0f} s", False)
        rep.note(f"{how} failed: {(proc.stderr or proc.stdout).strip()[-300:]}")
        inst.close()
        return None
    rep.add(
        f"{how} into a fresh venv ({label})",
        f"{secs:.1f} s",
        "",
        "",
        f"< {INSTALL_TARGET:.0f} s",
        secs < INSTALL_TARGET,
    )
    inst.package_dir = _package_dir(inst.python)
    if venv not in inst.package_dir.parents:
        rep.note(f"the fresh venv imports rnea from {inst.package_dir}, not from itself")
    return inst


def no_compiler_path(tmp: Path) -> Path:
    """A directory of symlinks to every program of /usr/bin and /bin but the compilers."""
    d = tmp / "bin-no-cc"
    d.mkdir()
    for src in ("/usr/bin", "/bin"):
        if not os.path.isdir(src):
            continue
        for name in os.listdir(src):
            if COMPILER.search(name) or (d / name).exists():
                continue
            os.symlink(os.path.join(src, name), d / name)
    return d


def run_env(inst: Install, tmp: Path, compiler: bool) -> dict:
    """The environment of a first use: an empty cache home; without ``compiler``, a PATH of
    the install's bin dir and a copy of /usr/bin without compilers, and CC/CXX unusable."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("NUMBA_CACHE_DIR", "RNEA_CACHE_DIR", "VIRTUAL_ENV")
    }
    env["XDG_CACHE_HOME"] = str(tmp / "cache")
    bin_dir = (
        str(Path(inst.rnea[0]).parent) if len(inst.rnea) == 1 else str(Path(inst.python).parent)
    )
    if not compiler:
        env["PATH"] = bin_dir + os.pathsep + str(no_compiler_path(tmp))
        env["CC"] = env["CXX"] = "/nonexistent"
        found = [
            c for c in ("cc", "c++", "gcc", "g++", "clang") if shutil.which(c, path=env["PATH"])
        ]
        if found:
            raise RuntimeError(f"compilers still on the reduced PATH: {found}")
    else:
        env["PATH"] = bin_dir + os.pathsep + os.environ.get("PATH", "")
    return env


# ---------------------------------------------------------------------------------------
# Snapshots of the directories a run might write to


def snapshot(roots) -> dict:
    """{path: (size, mtime_ns)} of every file under ``roots``."""
    files = {}
    for root in roots:
        for dirpath, _, names in os.walk(root):
            for name in names:
                p = os.path.join(dirpath, name)
                try:
                    st = os.lstat(p)
                except OSError:
                    continue
                files[p] = (st.st_size, st.st_mtime_ns)
    return files


def new_files(before: dict, after: dict) -> list[str]:
    """Files created or changed since ``before``, .pyc files (Python's own cache) aside."""
    return sorted(p for p, v in after.items() if before.get(p) != v and not p.endswith(".pyc"))


def third_party(path: str) -> str | None:
    """Why a new file is not rnea's doing, or None: pip's cache is written by the other
    processes of a shared machine (rnea runs no pip), and matplotlib keeps a font cache in
    a cache home it has not seen before (``rnea plot``)."""
    parts = Path(path).parts
    if "pip" in parts and ".cache" in parts:
        return "pip's cache, written by other processes"
    if "matplotlib" in parts and Path(path).name.startswith("fontlist"):
        return "matplotlib's font cache, from rnea plot in an empty cache home"
    return None


def summary(paths) -> str:
    """New files grouped by directory: ``dir: name, name, ... (k files)``."""
    groups = {}
    for p in paths:
        groups.setdefault(os.path.dirname(p), []).append(os.path.basename(p))
    parts = []
    for d, names in sorted(groups.items()):
        exts = sorted({os.path.splitext(n)[1] or n for n in names})
        parts.append(
            f"{d}/: {len(names)} ({', '.join(exts[:5])})"
            if len(names) > 3
            else f"{d}/: {', '.join(names)}"
        )
    return "; ".join(parts)


def watched_dirs(inst: Install, env: dict) -> list[Path]:
    roots = [inst.package_dir, Path.home() / ".cache", Path(env["XDG_CACHE_HOME"])]
    for var in ("XDG_CACHE_HOME", "NUMBA_CACHE_DIR", "RNEA_CACHE_DIR"):
        if os.environ.get(var):
            roots.append(Path(os.environ[var]))
    seen, out = set(), []
    for r in roots:
        r = r.resolve() if r.exists() else r
        if str(r) not in seen:
            seen.add(str(r))
            out.append(r)
    return out


# ---------------------------------------------------------------------------------------
# The measurements


def inputs(model, data_dir: Path, sizes: dict) -> dict:
    """The input file of each timed command (sized so one run takes about a second)."""
    return {
        "torques": data.trajectory_file(model, data_dir, sizes["torques"]),
        "mass-matrix": data.trajectory_file(model, data_dir, sizes["mass-matrix"]),
        "forward": data.forward_file(model, data_dir, sizes["forward"]),
        "simulate": data.torque_file(model, data_dir, sizes["simulate"]),
    }


def timed_commands(model, files: dict, out: Path) -> dict:
    q0, qd0 = data.initial_state(model)
    return {
        "torques": ["torques", model.name, files["torques"], "-o", out / "tau.csv"],
        "mass-matrix": ["mass-matrix", model.name, files["mass-matrix"], "-o", out / "M.csv"],
        "forward": ["forward", model.name, files["forward"], "-o", out / "qdd.csv"],
        "simulate": [
            "simulate",
            model.name,
            files["simulate"],
            f"--q0={q0}",
            f"--qd0={qd0}",
            "-o",
            out / "sim.csv",
        ],
    }


def every_command(model, data_dir: Path, out: Path) -> dict:
    """Each command of the CLI once, on small inputs: {name: args}."""
    traj = data.trajectory_file(model, data_dir, 2000)
    fwd = data.forward_file(model, data_dir, 2000)
    taus = data.torque_file(model, data_dir, 200)
    q0, qd0 = data.initial_state(model)
    ftip = ["--ftip", "0", "0", "0", "0", "0", "10"]
    cmds = {
        "torques --dump-dir": [
            "torques",
            model.name,
            traj,
            "-o",
            out / "e-tau.csv",
            "--dump-dir",
            out / "e-dump",
        ],
        "mass-matrix": ["mass-matrix", model.name, traj, "-o", out / "e-M.csv"],
        "gravity": ["gravity", model.name, traj, "-o", out / "e-g.csv"],
        "bias": ["bias", model.name, traj, "-o", out / "e-c.csv"],
        "tip-forces": ["tip-forces", model.name, traj, *ftip, "-o", out / "e-J.csv"],
        "forward": ["forward", model.name, fwd, "-o", out / "e-qdd.csv"],
        "simulate": [
            "simulate",
            model.name,
            taus,
            f"--q0={q0}",
            f"--qd0={qd0}",
            "-o",
            out / "e-sim.csv",
        ],
        "explain": ["explain", model.name, traj, "--row", "1"],
        "check": ["check", model.name],
        "derive": ["derive", traj, "--robot", model.name, "-o", out / "e-derived.csv"],
    }
    try:
        import matplotlib  # noqa: F401

        cmds["plot"] = ["plot", out / "e-tau.csv", "-o", out / "e-tau.png"]
    except ImportError:
        pass
    return cmds


def _warm(files):
    """Read the inputs once, so that a first run does not also pay for a cold disk."""
    for p in files:
        with open(p, "rb") as f:
            while f.read(1 << 22):
                pass


def first_use(rep, model, data_dir: Path, inst: Install, sizes: dict, compiler: bool, watch: bool):
    """First and second run of each timed command; with ``watch``, also every command
    once, and the new files in the package and cache directories."""
    where = f"{inst.label}, {'compiler on PATH' if compiler else 'no compiler on PATH'}"
    section(f"first use: {where}")
    files = inputs(model, data_dir, sizes)
    _warm(files.values())
    outputs = {}
    with scratch("rnea-first-") as tmp:
        env = run_env(inst, tmp, compiler)
        out = tmp / "out"
        out.mkdir()
        roots = [*watched_dirs(inst, env), out]
        before = snapshot(roots) if watch else {}
        for name, args in timed_commands(model, files, out).items():
            try:
                first, _ = run_cli(args, env=env, rnea=inst.rnea, cwd=out)
                second, _ = run_cli(args, env=env, rnea=inst.rnea, cwd=out)
            except CommandFailed as e:
                rep.add(
                    f"first use, {name} ({where})", "failed", "", "", f"<= {RATIO}x the 2nd", False
                )
                rep.note(str(e)[-300:])
                continue
            rows = sizes[name]
            rep.add(
                f"first use, {name} {rows:,} rows ({where})",
                f"1st {first:.2f} s",
                f"2nd {second:.2f} s",
                f"{first / second:.2f}x",
                f"<= {RATIO}x",
                first / second <= RATIO,
            )
            dest = Path(args[args.index("-o") + 1])
            outputs[name] = dest.read_bytes() if dest.exists() else b""
        if watch:
            failed = []
            for name, args in every_command(model, data_dir, out).items():
                proc = subprocess.run(
                    inst.rnea + [str(a) for a in args],
                    env=env,
                    cwd=out,
                    capture_output=True,
                    text=True,
                    check=False,
                )
                if proc.returncode != 0:
                    failed.append(f"{name}: {proc.stderr.strip()[-200:]}")
            after = snapshot(roots)
            # The outputs the commands were told to write are not "new files"; a file a
            # command drops in its working directory is.
            found = [
                p
                for p in new_files(before, after)
                if not p.startswith(str(out) + "/")
                or (
                    Path(p).parent == out
                    and not Path(p).name.startswith("e-")
                    and Path(p).name not in ("tau.csv", "M.csv", "qdd.csv", "sim.csv")
                )
            ]
            others = {}
            for p in found:
                why = third_party(p)
                if why:
                    others.setdefault(why, []).append(p)
            ours = [p for p in found if not third_party(p)]
            shown = summary(ours)
            rep.add(
                f"new files after every command once ({where})",
                f"{len(ours)}" + (f": {shown}" if shown else ""),
                "watched: " + ", ".join(str(r) for r in roots[:-1]) + ", the cwd",
                "",
                "none",
                not ours,
            )
            for why, paths in others.items():
                rep.note(
                    f"also new, not counted ({why}): "
                    + ", ".join(paths[:4])
                    + (" ..." if len(paths) > 4 else "")
                )
            for f in failed:
                rep.note(f"rnea {f}")
    return outputs


def bench_install(rep, isolated: bool):
    """Only the install time(s), each into a fresh venv."""
    section("pip install into a fresh venv")
    for iso in (False, True) if isolated else (False,):
        inst = fresh_install(rep, "build isolation" if iso else "no build isolation", iso)
        if inst is not None:
            inst.close()


def bench_first_use(rep, model, data_dir: Path, sizes: dict, fresh: bool, isolated: bool):
    """First use with and without a compiler; new files; the install time(s)."""
    results = {}
    for compiler in (True, False):
        if fresh:
            inst = fresh_install(rep, "fresh venv" + ("" if compiler else ", for no-compiler"))
            if inst is None:
                return
        else:
            inst = current_install()
        try:
            results[compiler] = first_use(
                rep, model, data_dir, inst, sizes, compiler, watch=compiler
            )
        finally:
            inst.close()
    if fresh and isolated:
        inst = fresh_install(rep, "build isolation", isolated=True)
        if inst is not None:
            inst.close()
    same = [k for k in results[True] if results[True][k] == results.get(False, {}).get(k)]
    differ = sorted(set(results[True]) - set(same))
    rep.add(
        "outputs without a compiler vs with one",
        f"{len(same)} identical" + (f", differ: {', '.join(differ)}" if differ else ""),
        "",
        "",
        "all identical",
        not differ,
    )
    if not fresh:
        rep.note(
            "first use ran in this environment (an empty $XDG_CACHE_HOME, not a new "
            "install): pass --fresh-venv for a fresh non-editable install"
        )
