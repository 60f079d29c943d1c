""".mot and .sto (OpenSim's Storage format): a coordinates file written here by hand from
OpenSim's documented layout (a header block ended by ``endheader``, tab-separated columns
named after the coordinates, ``inDegrees``) gives the torques of the same motion as CSV;
.sto outputs carry OpenSim's names and read back."""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from conftest import assert_one_line_error, invoke, read_csv, rnea_cli, write_csv
from random_chains import random_chain

import rnea


def motion(n, K=120, dt=0.01):
    t = np.arange(K) * dt
    w = np.arange(1, n + 1) * 0.9
    return t, 0.6 * np.sin(np.outer(t, w) + 0.3)


def write_mot(path, names, t, values, in_degrees, name="walk", sep="\t", n_rows=None):
    """An OpenSim coordinates file as its documentation lays it out."""
    lines = [
        name,
        "version=1",
        f"nRows={len(t) if n_rows is None else n_rows}",
        f"nColumns={len(names) + 1}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        "",
        "Units are S.I. units (second, meters, Newtons, ...)",
        "endheader",
        "\t".join(["time", *list(names)]),
    ]
    for r in range(len(t)):
        lines.append(sep.join(f"{x:.17g}" for x in [t[r], *values[r]]))
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def read_sto(path):
    """(header lines, column names, values) of an OpenSim table."""
    lines = path.read_text().splitlines()
    end = lines.index("endheader")
    names = lines[end + 1].split("\t")
    values = np.array([line.split("\t") for line in lines[end + 2 :]], dtype=float)
    return lines[:end], names, values


def test_coordinates_in_degrees_give_the_csv_torques(tmp_path):
    model = rnea.load_robot("ur5")
    t, q = motion(6)
    # Columns by coordinate name, in another order, and one the robot does not have.
    order = [3, 0, 5, 1, 4, 2]
    names = [model.joint_names[j] for j in order] + ["pelvis_tilt"]
    vals = np.column_stack([np.degrees(q[:, order]), np.zeros(len(t))])
    mot = write_mot(tmp_path / "walk.mot", names, t, vals, in_degrees=True)
    rnea_cli("torques", "ur5", mot, "--derive", "-o", tmp_path / "forces.sto")
    csv = write_csv(
        tmp_path / "walk.csv", ["t"] + [f"q{i}" for i in range(1, 7)], np.column_stack([t, q])
    )
    rnea_cli("torques", "ur5", csv, "--derive", "-o", tmp_path / "forces.csv")
    head, cols, got = read_sto(tmp_path / "forces.sto")
    _, ref = read_csv(tmp_path / "forces.csv")
    assert head == ["forces", "version=1", f"nRows={len(t)}", "nColumns=7", "inDegrees=no"]
    assert cols == ["time"] + [f"{j}_moment" for j in model.joint_names]
    np.testing.assert_array_equal(got[:, 0], t)
    np.testing.assert_allclose(got[:, 1:], ref[:, 1:], rtol=1e-7, atol=1e-7)
    # The same file in radians, space-separated rows.
    mot2 = write_mot(
        tmp_path / "rad.mot",
        names,
        t,
        np.column_stack([q[:, order], np.zeros(len(t))]),
        in_degrees=False,
        sep="   ",
    )
    r = rnea_cli("torques", "ur5", mot2, "--derive")
    np.testing.assert_allclose(read_csv(r.stdout)[1], ref, rtol=1e-9, atol=1e-9)


def test_sto_forces_read_back_and_prismatic_names(tmp_path):
    chain = random_chain(8, 3, ("revolute", "prismatic", "revolute"))
    d = chain.to_dict()
    for i, link in enumerate(d["links"]):
        link["joint"] = ["hip", "slide", "knee"][i]
    path = tmp_path / "leg.yaml"
    path.write_text(yaml.safe_dump(d))
    model = rnea.load_robot(str(path))
    t, q = motion(3, K=40)
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    header = ["time"] + [f"{g}{i}" for g in ("q", "qd", "qdd") for i in (1, 2, 3)]
    src = write_csv(tmp_path / "m.csv", header, np.column_stack([t, q, qd, qdd]))
    rnea_cli("torques", path, src, "-o", tmp_path / "f.sto")
    _, cols, tau = read_sto(tmp_path / "f.sto")
    assert cols == ["time", "hip_moment", "slide_force", "knee_moment"]
    np.testing.assert_allclose(
        tau[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd), rtol=1e-12, atol=1e-12
    )
    # Forces in, motion out (and back): simulate reads <joint>_moment / _force as tau.
    # --degrees: --q0 and --qd0 in degrees for the revolute joints too.
    deg = np.array([np.degrees(1.0), 1.0, np.degrees(1.0)])
    rnea_cli(
        "simulate",
        path,
        tmp_path / "f.sto",
        "--q0",
        ",".join(map(repr, (q[0] * deg).tolist())),
        "--qd0",
        ",".join(map(repr, (qd[0] * deg).tolist())),
        "--degrees",
        "-o",
        tmp_path / "sim.mot",
    )
    head, cols, sim = read_sto(tmp_path / "sim.mot")
    assert "inDegrees=yes" in head
    assert cols[:4] == ["time", "hip", "slide", "knee"]
    assert cols[4] == "hip_u"
    assert cols[-1] == "knee_dudt"
    # Read back: inDegrees=yes converts the angles, the prismatic column stays metres.
    r = rnea_cli("torques", path, tmp_path / "sim.mot")
    tau_back = read_csv(r.stdout)[1][:, 1:]
    np.testing.assert_allclose(sim[0, 1:4], q[0] * deg, rtol=1e-12)
    # The motion those torques give is the motion they came from (to the error of the
    # finite differences that made qd and qdd).
    np.testing.assert_allclose(sim[:, 1:4] / deg, q, atol=0.05)
    np.testing.assert_allclose(tau_back, tau[:, 1:], rtol=1e-6, atol=1e-6)


UR5_MOT = "time\t" + "\t".join(rnea.load_robot("ur5").joint_names)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("walk\nversion=1\ntime\tj1\n0\t1\n", "no 'endheader' line"),
        (
            f"walk\nnRows=3\nendheader\n{UR5_MOT}\n0\t1\t2\t3\t4\t5\t6\n",
            "nRows=3 in the header, but 1 data rows",
        ),
        ("walk\nnColumns=4\nendheader\ntime\tq\n0\t1\n", "nColumns=4 in the header, but 2"),
        ("walk\ninDegrees=maybe\nendheader\ntime\tq\n0\t1\n", "inDegrees: expected yes or no"),
        (
            f"walk\nendheader\n{UR5_MOT}\n0\tx\t2\t3\t4\t5\t6\n",
            "line 4 (row 1), column shoulder_pan_joint: expected a number, got 'x'",
        ),
        (
            f"walk\nendheader\n{UR5_MOT}\n0 1 2 3 4 5 6\n\n0\t1\t2\t3\t4\t5\t6\t7\n",
            "line 6: expected 7 values like the column names, got 8",
        ),
        # The numbers a CSV table takes, and no others ("1_0" is 10 to Python's float()).
        (f"walk\nendheader\n{UR5_MOT}\n0\t1_0\t2\t3\t4\t5\t6\n", "expected a number, got '1_0'"),
        (f"walk\nendheader\n{UR5_MOT}\n0\t\uff11\t2\t3\t4\t5\t6\n", "expected a number"),
        ("walk\nendheader\n\n", "no column names after 'endheader'"),
    ],
)
def test_bad_files(tmp_path, workdir, text, fragment):
    (tmp_path / "bad.mot").write_text(text)
    r = invoke(["gravity", "ur5", str(tmp_path / "bad.mot")])
    assert_one_line_error(r, "bad.mot", fragment)


def test_a_large_file_is_streamed_in_bounded_memory(tmp_path):
    """Read in chunks as a CSV table: the memory peak stays a fraction of an 8 MB file
    (reading it whole took some 31 times its size; the pieces' three buffers of 1 MB, one
    parsed, one read ahead, one being read, are most of it), and every value is read."""
    import tracemalloc

    from rnea.io.reader import TableReader

    names = list(rnea.load_robot("ur5").joint_names)
    rows = 90_000
    t, q = motion(6, K=rows, dt=0.001)
    path = write_mot(tmp_path / "big.mot", names, t, q, in_degrees=False, sep=" \t ")
    size = (tmp_path / "big.mot").stat().st_size
    assert size > 8e6
    tracemalloc.start()
    try:
        with TableReader(path) as reader:
            reader.chunk_bytes = 1 << 20
            total, last = 0, None
            for chunk in reader.chunks(["time", *names]):
                total += chunk.rows
                last = chunk.columns[names[5]][-1]
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert total == rows
    assert last == q[-1, 5]
    assert peak < 0.6 * size, (peak, size)


def test_white_space_and_line_ends_as_written(tmp_path, workdir):
    """Spaces, tabs, CRLF and blank lines between rows: the same numbers as the CSV."""
    names = list(rnea.load_robot("ur5").joint_names)
    t, q = motion(6, K=30)
    plain = write_mot(tmp_path / "a.mot", names, t, q, in_degrees=False)
    text = (tmp_path / "a.mot").read_text().replace("\n", "\r\n").replace("\t", "  \t ")
    (tmp_path / "b.mot").write_text(text.replace("\r\n0.0", "\r\n\r\n  0.0", 1), newline="")
    a = invoke(["gravity", "ur5", plain])
    b = invoke(["gravity", "ur5", str(tmp_path / "b.mot")])
    assert a.exit_code == 0, b.output
    assert b.exit_code == 0, b.output
    assert a.stdout == b.stdout
    assert len(a.stdout.splitlines()) == 31


def test_out_of_memory_names_the_file(tmp_path, workdir, monkeypatch):
    from rnea.io import codec

    names = list(rnea.load_robot("ur5").joint_names)
    t, q = motion(6, K=20)
    path = write_mot(tmp_path / "walk.mot", names, t, q, in_degrees=False)

    def no_memory(*args):
        raise MemoryError

    monkeypatch.setattr(codec, "parse", no_memory)
    monkeypatch.setattr(codec, "parse_blocks", no_memory)
    r = invoke(["gravity", "ur5", path, "-o", "g.csv"])
    assert_one_line_error(r, "walk.mot", "out of memory")
