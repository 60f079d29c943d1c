"""rnea plot: a readable PNG with one subplot per selected column."""

from __future__ import annotations

import sys

import pytest

import rnea
from rnea.errors import RneaError

pytest.importorskip("matplotlib")
import matplotlib.image
from conftest import invoke, trajectory_text

from rnea.explain.plot import Column, plot_table


@pytest.fixture
def tables(workdir):
    """torques and dumps of a 40-row planar-2r trajectory, in the scratch directory."""
    model = rnea.load_robot("planar-2r")
    (workdir / "traj.csv").write_text(trajectory_text(model, rows=40, seed=1))
    result = invoke(["torques", "planar-2r", "traj.csv", "-o", "tau.csv", "--dump-dir", "dump"])
    assert result.exit_code == 0, result.output
    return workdir


def png_shape(path):
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    return matplotlib.image.imread(path).shape


def test_torque_file(tables):
    fig = plot_table("tau.csv", "tau.png", kinds=rnea.load_robot("planar-2r").kinds)
    assert len(fig.axes) == 2
    assert [ax.get_title(loc="left") for ax in fig.axes] == ["tau1 [N m]", "tau2 [N m]"]
    assert fig.axes[-1].get_xlabel() == "t [s]"
    h, w, channels = png_shape(tables / "tau.png")
    assert h >= 400
    assert w >= 600
    assert channels in (3, 4)
    # One line per subplot, with every row of the file.
    assert all(len(ax.lines) == 1 and len(ax.lines[0].get_xdata()) == 40 for ax in fig.axes)


def test_dump_files_and_selection(tables):
    fig = plot_table("dump/twists.csv", "tw.png")
    assert len(fig.axes) == 12
    titles = [ax.get_title(loc="left") for ax in fig.axes]
    assert "V1_wz [rad/s]" in titles
    assert "V2_vx [m/s]" in titles
    assert png_shape(tables / "tw.png")[1] > png_shape(tables / "tw.png")[0]  # 2 x 6 grid
    assert len(plot_table("dump/twists.csv", links="2").axes) == 6
    assert len(plot_table("dump/wrenches.csv", quantities="fx,fy,mz").axes) == 6
    assert len(plot_table("dump/wrenches.csv", links="1", quantities="F_fy").axes) == 1
    fig = plot_table("dump/accelerations.csv", select="Vdot2_vy,Vdot1_wz")
    assert [ax.get_title(loc="left") for ax in fig.axes] == [
        "Vdot1_wz [rad/s^2]",
        "Vdot2_vy [m/s^2]",
    ]
    assert len(plot_table("traj.csv").axes) == 6  # q, qd, qdd for 2 joints
    assert len(plot_table("dump/transforms.csv").axes) == 24


def test_cli_writes_the_png(tables):
    result = invoke(
        ["plot", "dump/wrenches.csv", "-o", "w.png", "--links", "1,2", "--quantities", "fx,fy"]
    )
    assert result.exit_code == 0, result.output
    assert "w.png (4 plots)" in result.stderr
    assert len(png_shape(tables / "w.png")) == 3
    result = invoke(["plot", "tau.csv", "-o", "tau.svg", "--robot", "planar-2r"])
    assert result.exit_code == 0
    assert (tables / "tau.svg").read_text().lstrip().startswith("<?xml")


def test_row_index_without_time_column(workdir):
    (workdir / "x.csv").write_text("tau1,ftip_fz,load\n1,2,3\n2,3,4\n3,5,6\n")
    fig = plot_table("x.csv")
    assert fig.axes[-1].get_xlabel() == "row"
    assert [ax.get_title(loc="left") for ax in fig.axes] == [
        "tau1 [N m or N]",
        "ftip_fz [N]",
        "load",
    ]


def test_units_by_name():
    assert Column.parse("Vdot3_wy").unit() == "rad/s^2"
    assert Column.parse("F2_fz").unit() == "N"
    assert Column.parse("T1_pz").unit() == "m"
    assert Column.parse("qd2").unit(("revolute", "prismatic")) == "m/s"
    assert Column.parse("tau_rb1").unit(("revolute",)) == "N m"


def test_too_many_columns(workdir):
    header = ",".join(f"c{i}" for i in range(60))
    (workdir / "wide.csv").write_text(header + "\n" + ",".join(["1"] * 60) + "\n")
    with pytest.raises(RneaError, match="60 columns selected"):
        plot_table("wide.csv")


@pytest.mark.parametrize(
    ("args", "fragments"),
    [
        (["plot", "tau.csv", "-o", "x.png", "--select", "tau9"], ["--select: no column tau9"]),
        (["plot", "tau.csv", "-o", "x.png", "--links", "7"], ["no column left to plot"]),
        (["plot", "tau.csv", "-o", "x.jpg"], ["x.jpg", "must end in .png"]),
        (["plot", "tau.csv", "-o", "nodir/x.png"], ["output directory does not exist"]),
        (["plot", "missing.csv", "-o", "x.png"], ["missing.csv"]),
        (["plot", "tau.csv", "-o", "x.png", "--links", "a"], ["--links: expected numbers"]),
    ],
)
def test_bad_requests_are_one_line(tables, fails, args, fragments):
    fails(args, *fragments)


def test_missing_matplotlib_is_one_line(tables, fails, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    fails(["plot", "tau.csv", "-o", "x.png"], "needs matplotlib", "rnea[plot]")


def test_png_looked_at(tables):
    """The picture has ink: lines and text on a white background, not an empty canvas."""
    plot_table("dump/wrenches.csv", "w.png", quantities="fx,fy")
    img = matplotlib.image.imread(tables / "w.png")[..., :3]
    dark = (img.mean(axis=2) < 0.5).mean()
    coloured = (img.std(axis=2) > 0.15).mean()
    assert 0.005 < dark < 0.2
    assert coloured > 0.001


def test_time_column_by_columns_map_and_x(workdir):
    """A table whose time column is 'stamp' (as written after -c t=stamp): -c t=stamp
    plots against it, --x against any column; a column that is not there is one line."""
    import numpy as np

    t = np.linspace(2.0, 3.0, 30)
    lines = ["stamp,tau1,tau2,q1"] + [
        ",".join(repr(float(v)) for v in (a, np.sin(a), np.cos(a), 2 * a)) for a in t
    ]
    (workdir / "tau.csv").write_text("\n".join(lines) + "\n")
    fig = plot_table("tau.csv", columns=rnea.io.columns.ColumnMap(time="stamp"))
    assert len(fig.axes) == 3  # stamp is the x axis, not a subplot
    line = fig.axes[0].lines[0]
    np.testing.assert_array_equal(line.get_xdata(), t)
    np.testing.assert_array_equal(line.get_ydata(), np.sin(t))
    assert {ax.get_xlabel() for ax in fig.axes} == {"stamp [s]", ""}
    fig = plot_table("tau.csv", x="q1")
    assert [ax.get_title(loc="left") for ax in fig.axes][:2] == ["stamp", "tau1 [N m or N]"]
    np.testing.assert_array_equal(fig.axes[1].lines[0].get_xdata(), 2 * t)
    assert {ax.get_xlabel() for ax in fig.axes} == {"q1 [rad or m]", ""}
    result = invoke(["plot", "tau.csv", "-c", "t=stamp", "-o", "a.png"])
    assert result.exit_code == 0, result.output
    assert "(2 plots)" not in result.stderr
    assert "(3 plots)" in result.stderr
    assert invoke(["plot", "tau.csv", "--x", "q1", "-o", "b.png"]).exit_code == 0


def test_x_and_time_columns_that_are_not_there(workdir, fails):
    (workdir / "tau.csv").write_text("stamp,tau1\n0,1\n1,2\n")
    fails(["plot", "tau.csv", "--x", "time", "-o", "OUT.png"], "tau.csv", "--x: no column 'time'")
    fails(
        ["plot", "tau.csv", "-c", "t=when", "-o", "OUT.png"],
        "tau.csv",
        "time column 'when' (-c t=when) not in the header",
    )
