"""What a plain command imports: a short run's start-up is mostly imports, so a module that
the run does not use stays unimported (the derivation module for a run without --derive,
pandas, pyarrow and polars for CSV in and out)."""

import subprocess
import sys

import numpy as np

#: Modules a plain ``rnea torques`` CSV run must not import.
UNUSED = ("rnea.jobs.differentiate", "pandas", "pyarrow", "polars", "scipy", "matplotlib")


def _imported_by(args, modules=UNUSED):
    code = (
        "import sys; from rnea.cli.main import cli\n"
        "try:\n"
        f"    cli({args!r}, standalone_mode=False)\n"
        "finally:\n"
        f"    print(' '.join(m for m in {modules!r} if m in sys.modules))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout.split(), done.stderr


def _ten_rows(path):
    rng = np.random.default_rng(3)
    header = ["t"] + [f"{g}{j}" for g in ("q", "qd", "qdd") for j in range(1, 7)]
    rows = np.column_stack([np.arange(10) * 1e-3, rng.normal(size=(10, 18)) * 0.5])
    np.savetxt(path, rows, delimiter=",", header=",".join(header), comments="")
    return path


def test_a_plain_torques_run_imports_no_module_it_does_not_use(tmp_path):
    src = _ten_rows(tmp_path / "ten.csv")
    args = ["torques", "ur5", str(src), "-o", str(tmp_path / "tau.csv")]
    imported, stderr = _imported_by(args)
    assert imported == [], imported
    assert stderr == ""
    assert len((tmp_path / "tau.csv").read_text().splitlines()) == 11


def test_a_run_with_derive_still_has_its_module_and_its_note(tmp_path):
    """The lazy import is only skipped where nothing needs it: --derive imports the
    derivation module and says what it chose."""
    src = _ten_rows(tmp_path / "ten.csv")
    args = ["torques", "ur5", str(src), "-o", str(tmp_path / "tau.csv"), "--derive"]
    imported, stderr = _imported_by(args, ("rnea.jobs.differentiate",))
    assert imported == ["rnea.jobs.differentiate"]
    assert "rnea: note:" in stderr or "rnea: warning:" in stderr, stderr
