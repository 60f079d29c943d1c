"""The table functions read a table's columns where they lie (rnea.jobs.frames._direct: the
compiled core stages and checks them in one pass and writes into the output's columns):
the same table out, bit for bit, as the job the command runs, for pandas, polars and
pyarrow tables, any column order, strided and chunked columns, extra columns, a floating
base and joint friction; and every table that path does not take (NaN, nulls, other
dtypes, degrees, angles that look like degrees, a bad base quaternion, mimic joints) goes
through the job, with the job's numbers, errors and warnings."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pytest

import rnea
from rnea.jobs import frames
from rnea.trajectory import sine_trajectory

try:
    import polars as pl
except ImportError:
    pl = None

URDF = Path(__file__).parent / "data" / "urdf"
FTIP = np.array([0.3, -0.2, 0.1, 2.0, -1.0, 4.0])


def trajectory(model, N=700, seed=4):
    """{name: column} of t, q, qd, qdd and tau (the arrays' own inverse dynamics)."""
    _, q, qd, qdd = sine_trajectory(model.n, N, seed=seed)
    tau = rnea.inverse_dynamics(model, q, qd, qdd)
    cols = {"t": np.arange(N) * 2e-3}
    for g, x in (("q", q), ("qd", qd), ("qdd", qdd), ("tau", tau)):
        cols.update({f"{g}{j + 1}": x[:, j].copy() for j in range(model.n)})
    return cols


def frame(cols, index=True):
    df = pd.DataFrame(np.column_stack(list(cols.values())), columns=list(cols))
    if index:
        df.index = pd.Index(np.arange(len(df)) * 3 + 11, name="sample")
    return df


KINDS = {
    "pandas": frame,
    "pandas-columns": lambda cols: pd.DataFrame(cols),  # one block per column
    "pyarrow": pa.table,
    "pyarrow-chunked": lambda cols: pa.concat_tables(
        [pa.table(cols).slice(0, 250), pa.table(cols).slice(250, 1), pa.table(cols).slice(251)]
    ),
    "dict": dict,
}
if pl is not None:
    KINDS["polars"] = pl.DataFrame
    KINDS["polars-chunked"] = lambda cols: pl.concat(
        [pl.DataFrame(cols)[:250], pl.DataFrame(cols)[250:251], pl.DataFrame(cols)[251:]],
        rechunk=False,
    )

CALLS = {
    "torques": (rnea.torques, {}),
    "torques-ftip": (rnea.torques, {"ftip": FTIP, "threads": 1}),
    "gravity": (rnea.gravity_table, {}),
    "bias": (rnea.bias_table, {"names": "joints"}),
    "tip_forces": (rnea.tip_forces_table, {"ftip": FTIP}),
    "mass_matrix": (rnea.mass_matrix_table, {"threads": 2}),
    "forward": (rnea.forward_table, {}),
    "kinematics": (rnea.kinematics_table, {"frames": ["wrist_3_link"]}),
    "kinematics-frames": (
        rnea.kinematics_table,
        {"frames": "forearm_link,base,wrist_3_link", "reference": "aligned"},
    ),
    "kinematics-all": (
        rnea.kinematics_table,
        {"frames": "wrist_3_link,base", "jacobian": True, "com": True, "reference": "world"},
    ),
}


@pytest.fixture
def taken(monkeypatch):
    """The results of frames._direct in this test (True: the direct path made the table)."""
    seen = []
    real = frames._direct

    def spy(*args, **kwargs):
        out = real(*args, **kwargs)
        seen.append(out is not None)
        return out

    monkeypatch.setattr(frames, "_direct", spy)
    return seen


def by_job(fn, *args, **kwargs):
    """``fn`` with the direct path off: the job reads the table (the reference)."""
    real = frames._direct
    frames._direct = lambda *a, **k: None
    try:
        return fn(*args, **kwargs)
    finally:
        frames._direct = real


def assert_same(a, b):
    assert type(a) is type(b)
    if isinstance(a, pd.DataFrame):
        pd.testing.assert_frame_equal(a, b, check_exact=True)
        assert a.columns.dtype == b.columns.dtype
        np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    elif pl is not None and isinstance(a, pl.DataFrame):
        assert a.schema == b.schema
        np.testing.assert_array_equal(a.to_numpy(), b.to_numpy())
    else:
        assert a.schema == b.schema
        assert a.equals(b)


def values(out, name):
    if isinstance(out, pd.DataFrame):
        return out[name].to_numpy()
    return np.asarray(out[name])


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("call", sorted(CALLS))
def test_direct_is_the_job_bit_for_bit(kind, call, taken):
    model = rnea.load_robot("ur5")
    fn, kw = CALLS[call]
    table = KINDS[kind](trajectory(model))
    out = fn(model, table, **kw)
    assert taken == [True]
    assert_same(out, by_job(fn, model, table, **kw))


def test_direct_against_the_array_functions(taken):
    model = rnea.load_robot("panda")  # joint friction, added as inverse_dynamics adds it
    cols = trajectory(model, 300)
    q, qd, qdd, tau = (
        np.column_stack([cols[f"{g}{j + 1}"] for j in range(7)]) for g in ("q", "qd", "qdd", "tau")
    )
    df = frame(cols)
    out = rnea.torques(model, df)
    np.testing.assert_array_equal(out[[f"tau{j + 1}" for j in range(7)]].to_numpy(), tau)
    np.testing.assert_array_equal(out["t"].to_numpy(), cols["t"])
    assert out.index.equals(df.index)
    M = rnea.mass_matrix_table(model, df).to_numpy()[:, 1:]
    np.testing.assert_array_equal(M, rnea.mass_matrix(model, q).reshape(len(q), -1))
    g = rnea.gravity_table(model, df).to_numpy()[:, 1:]
    np.testing.assert_array_equal(g, rnea.gravity_torques(model, q))
    c = rnea.bias_table(model, df).to_numpy()[:, 1:]
    np.testing.assert_array_equal(c, rnea.bias_torques(model, q, qd))
    J = rnea.tip_forces_table(model, df, ftip=FTIP).to_numpy()[:, 1:]
    np.testing.assert_array_equal(J, rnea.tip_torques(model, q, FTIP))
    a = rnea.forward_table(model, df).to_numpy()[:, 1:]
    np.testing.assert_array_equal(a, rnea.forward_dynamics(model, q, qd, tau))
    np.testing.assert_allclose(a, qdd, atol=1e-8)  # forward inverts inverse dynamics
    assert taken == [True] * 6


def test_column_orders_strides_maps_and_extras(taken):
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 500)
    names = list(cols)
    rng = np.random.default_rng(1)
    shuffled = {c: cols[c] for c in rng.permutation(names)}
    # A DataFrame over a row-major array: each column at a stride of the row's length.
    rows = np.column_stack(list(shuffled.values()))
    strided = pd.DataFrame(rows, columns=list(shuffled), copy=False)
    assert not strided.iloc[:, 0].to_numpy().flags.c_contiguous or strided.shape[1] == 1
    renamed = {
        (
            "stamp"
            if c == "t"
            else c.replace("qd", "v")
            if c.startswith("qd") and not c.startswith("qdd")
            else c
        ): x
        for c, x in cols.items()
    }
    extra = dict(cols, label=np.arange(500), note_x=np.full(500, np.nan))
    sliced = pa.table(cols).slice(7, 400)  # an offset into every column's buffer
    cases = [
        (shuffled, {}),
        (strided, {}),
        (pd.DataFrame(renamed), {"columns": {"qd": "v{i}", "t": "stamp"}}),
        (frame(extra), {}),
        (sliced, {}),
        (pd.DataFrame(cols).iloc[::2], {}),  # every other row: the job's rule on a copy
    ]
    for table, kw in cases:
        out = rnea.torques(model, table, **kw)
        assert_same(out, by_job(rnea.torques, model, table, **kw))
    assert taken == [True] * len(cases)
    ref = rnea.torques(model, pd.DataFrame(cols))
    np.testing.assert_array_equal(values(rnea.torques(model, sliced), "tau3"), ref["tau3"][7:407])


def test_a_floating_base_and_its_quaternion(taken):
    model = rnea.load_robot(URDF / "ur5_robot.urdf", floating=True)
    N = 400
    cols = trajectory(rnea.load_robot("ur5"), N)
    cols = {k: v for k, v in cols.items() if not k.startswith("tau")}
    rng = np.random.default_rng(3)
    quat = rng.normal(size=(N, 4))
    quat /= np.linalg.norm(quat, axis=1)[:, None]
    base = dict(zip(("x", "y", "z"), rng.normal(size=(3, N)))) | dict(
        zip(("qw", "qx", "qy", "qz"), quat.T)
    )
    for c in ("wx", "wy", "wz", "vx", "vy", "vz"):
        base[c], base["d" + c] = rng.normal(size=N), rng.normal(size=N)
    cols |= {f"base_{k}": v for k, v in base.items()}
    df = frame(cols)
    calls = [
        (rnea.torques, {}),
        (rnea.mass_matrix_table, {}),
        (rnea.gravity_table, {}),
        (rnea.bias_table, {"threads": 1}),
        (rnea.tip_forces_table, {"ftip": FTIP}),
    ]
    for fn, kw in calls:
        assert_same(fn(model, df, **kw), by_job(fn, model, df, **kw))
    # Only the columns each reads: gravity the pose, bias the twist.
    motion = [f"base_{d}{c}" for d in ("", "d") for c in ("wx", "wy", "wz", "vx", "vy", "vz")]
    twistless = df.drop(columns=motion)
    assert_same(rnea.gravity_table(model, twistless), by_job(rnea.gravity_table, model, twistless))
    # Forward dynamics: torques in, under the wrench on the base where the table has it.
    pushed = df.assign(**{f"tau{j + 1}": rng.normal(size=N) for j in range(6)})
    wrenched = pushed.assign(
        **{f"base_{c}": rng.normal(size=N) for c in ("mx", "my", "mz", "fx", "fy", "fz")}
    )
    for table in (pushed, wrenched):
        assert_same(rnea.forward_table(model, table), by_job(rnea.forward_table, model, table))
    assert taken == [True] * 8
    tau = np.column_stack(
        [wrenched[c] for c in ("base_mx", "base_my", "base_mz", "base_fx", "base_fy", "base_fz")]
        + [wrenched[f"tau{j + 1}"] for j in range(6)]
    )
    acc = rnea.forward_dynamics(
        model,
        q_of(wrenched, "q"),
        q_of(wrenched, "qd"),
        tau,
        base=rnea.BaseState(pose_of(wrenched), twist_of(wrenched)),
    )
    np.testing.assert_array_equal(rnea.forward_table(model, wrenched).to_numpy()[:, 1:], acc)
    pose = np.column_stack([cols[f"base_{c}"] for c in ("x", "y", "z", "qw", "qx", "qy", "qz")])
    twist = np.column_stack([cols[f"base_{c}"] for c in ("wx", "wy", "wz", "vx", "vy", "vz")])
    dtwist = np.column_stack([cols[f"base_d{c}"] for c in ("wx", "wy", "wz", "vx", "vy", "vz")])
    q, qd, qdd = (
        np.column_stack([cols[f"{g}{j + 1}"] for j in range(6)]) for g in ("q", "qd", "qdd")
    )
    tau = rnea.inverse_dynamics(model, q, qd, qdd, base=rnea.BaseState(pose, twist, dtwist))
    np.testing.assert_array_equal(rnea.torques(model, df).to_numpy()[:, 1:], tau)
    # A quaternion off 1: the job's error, naming the row.
    bad = df.copy()
    bad.loc[bad.index[5], "base_qw"] += 1e-3
    with pytest.raises(rnea.RneaError) as direct:
        rnea.torques(model, bad)
    with pytest.raises(rnea.RneaError) as job:
        by_job(rnea.torques, model, bad)
    assert str(direct.value) == str(job.value)
    assert "row 6" in str(direct.value)


def q_of(df, g, n=6):
    return np.column_stack([df[f"{g}{j + 1}"] for j in range(n)])


def pose_of(df):
    return np.column_stack([df[f"base_{c}"] for c in ("x", "y", "z", "qw", "qx", "qy", "qz")])


def twist_of(df):
    return np.column_stack([df[f"base_{c}"] for c in ("wx", "wy", "wz", "vx", "vy", "vz")])


def _same_failure(fn, model, table, *args, **kw):
    """``fn`` fails as the job fails: the same message."""
    with pytest.raises(rnea.RneaError) as direct:
        fn(model, table, *args, **kw)
    with pytest.raises(rnea.RneaError) as job:
        by_job(fn, model, table, *args, **kw)
    assert str(direct.value) == str(job.value)
    return str(direct.value)


def test_tables_the_direct_path_leaves_to_the_job(taken):
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 300)
    df = frame(cols)
    nan = df.copy()
    nan.loc[nan.index[17], "qd2"] = np.nan
    assert "not finite" in _same_failure(rnea.torques, model, nan)
    assert "row 18" in _same_failure(rnea.forward_table, model, nan)
    for fn in (rnea.torques, rnea.bias_table, rnea.forward_table):
        assert_same(
            fn(model, nan, allow_nonfinite=True), by_job(fn, model, nan, allow_nonfinite=True)
        )
    inf_t = df.copy()
    inf_t.loc[inf_t.index[3], "t"] = np.inf  # the time column is checked too
    assert "not finite" in _same_failure(rnea.gravity_table, model, inf_t)
    nullable = df.astype({"q3": "Float64"})
    nullable.loc[nullable.index[2], "q3"] = pd.NA
    assert_same(
        rnea.torques(model, nullable, allow_nonfinite=True),
        by_job(rnea.torques, model, nullable, allow_nonfinite=True),
    )
    nulls = pa.table(cols).set_column(1, "q1", pa.array([None, *cols["q1"][1:]], pa.float64()))
    assert "missing value" in _same_failure(rnea.mass_matrix_table, model, nulls)
    ints = df.assign(q4=np.arange(300) % 3)  # an integer column the job converts
    assert_same(rnea.torques(model, ints), by_job(rnea.torques, model, ints))
    text = df.assign(label=["a"] * 300)  # a string column among the others
    assert_same(rnea.torques(model, text), by_job(rnea.torques, model, text))
    assert "q7" in _same_failure(rnea.torques, model, df.assign(q7=0.0))
    assert_same(
        rnea.torques(model, df.assign(q7=0.0), ignore_extra=True),
        by_job(rnea.torques, model, df, ignore_extra=True),
    )
    assert "missing" in _same_failure(rnea.torques, model, df.drop(columns=["qdd2"]))
    assert_same(
        rnea.torques(model, df, degrees=True), by_job(rnea.torques, model, df, degrees=True)
    )
    assert_same(
        rnea.forward_table(model, df, degrees=True),
        by_job(rnea.forward_table, model, df, degrees=True),
    )
    assert_same(
        rnea.torques(model, df, start=0.1, every=2),
        by_job(rnea.torques, model, df, start=0.1, every=2),
    )
    empty = df.iloc[:0]
    assert_same(rnea.torques(model, empty), by_job(rnea.torques, model, empty))
    # Angles that look like degrees (whole numbers, past three turns, past 3x the limits):
    # the job's warning, once, and its numbers.
    degrees = df.copy()
    for j in range(1, 7):
        degrees[f"q{j}"] = np.round(np.degrees(df[f"q{j}"]))
    fast = df.copy()
    fast["qd2"] = df["qd2"] * 57.3
    for table in (degrees, fast):
        for fn in (rnea.torques, rnea.bias_table):
            with pytest.warns(UserWarning, match="look like degrees") as direct:
                out = fn(model, table)
            with pytest.warns(UserWarning, match="look like degrees") as job:
                ref = by_job(fn, model, table)
            assert [str(w.message) for w in direct] == [str(w.message) for w in job]
            assert_same(out, ref)
    # The direct path took one: ignore_extra=True, which reads the table without q7.
    assert taken.count(True) == 1


def test_plain_tables_say_nothing(taken):
    model = rnea.load_robot("ur5")
    df = frame(trajectory(model, 300))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for fn, kw in CALLS.values():
            fn(model, df, **kw)
    assert taken == [True] * len(CALLS)


def test_mimic_joints_go_through_the_job(taken):
    model = rnea.load_robot(URDF / "mimic_chain.urdf")
    nu = model.coordinates.nv
    _, q, qd, qdd = sine_trajectory(nu, 200, seed=2)
    cols = {
        f"{g}{j + 1}": x[:, j] for g, x in (("q", q), ("qd", qd), ("qdd", qdd)) for j in range(nu)
    }
    out = rnea.torques(model, pd.DataFrame(cols))
    np.testing.assert_array_equal(out.to_numpy(), rnea.inverse_dynamics(model, q, qd, qdd))
    assert taken == [False]


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_simulate_is_the_job_bit_for_bit(kind, taken):
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 400)
    sim = {c: x for c, x in cols.items() if c == "t" or c.startswith("tau")}
    table = KINDS[kind](sim)
    q0, qd0 = (np.array([cols[f"{g}{j + 1}"][0] for j in range(6)]) for g in ("q", "qd"))
    for kw in ({}, {"qd0": qd0, "dt": 5e-4, "ftip": FTIP}, {"names": "joints"}):
        out = rnea.simulate_table(model, table, q0, **kw)
        assert_same(out, by_job(rnea.simulate_table, model, table, q0, **kw))
    assert taken == [True] * 3
    # Integrating tau = ID(q, qd, qdd) from the start follows q (the arrays' simulate).
    ref = rnea.simulate(
        model, sim["t"], np.column_stack([sim[f"tau{j + 1}"] for j in range(6)]), q0, qd0
    )
    out = rnea.simulate_table(model, table, q0, qd0)
    np.testing.assert_array_equal(values(out, "q4"), ref.q[:, 3])


def test_simulations_the_job_refuses(taken):
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 400)
    sim = pd.DataFrame({c: x for c, x in cols.items() if c == "t" or c.startswith("tau")})
    q0 = np.zeros(6)
    back = sim.copy()
    back.loc[back.index[9], "t"] = back["t"].iloc[8]  # time must increase
    assert "increase" in _same_failure(rnea.simulate_table, model, back, q0)
    ms = sim.assign(t=np.arange(400.0))  # milliseconds given as seconds
    assert "ms" in _same_failure(rnea.simulate_table, model, ms, q0)
    assert_same(
        rnea.simulate_table(model, ms, q0, time_unit="ms"),
        by_job(rnea.simulate_table, model, ms, q0, time_unit="ms"),
    )
    wild = sim.copy()
    wild["tau2"] = 1e9  # a torque that throws the arm: the state stops being finite
    assert "diverged" in _same_failure(rnea.simulate_table, model, wild, q0)
    assert "q0" in _same_failure(rnea.simulate_table, model, sim, np.zeros(5))
    assert taken.count(True) == 1  # time_unit="ms"


def test_joint_terms_column_by_column_are_inverse_dynamics_bits(taken):
    """Armature, viscous, Coulomb both ways and an offset on every joint, velocities through
    zero and over many magnitudes: the torques table is inverse_dynamics' bits."""
    d = rnea.load_robot("ur5").to_dict()
    rng = np.random.default_rng(8)
    for link in d["links"]:
        link.update(
            armature=float(rng.uniform(0.01, 0.2)), viscous=float(rng.uniform(0.1, 2)),
            coulomb_pos=float(rng.uniform(0.1, 3)), coulomb_neg=float(rng.uniform(0.1, 3)),
            coulomb_velocity=float(rng.uniform(0.01, 0.1)), offset=float(rng.normal()),
        )  # fmt: skip
    model = rnea.from_dict(d, "ur5-friction")
    for N in (1, 13, 777):
        cols = trajectory(model, N, seed=N)
        for j in range(6):
            scale = 10 ** rng.uniform(-5, 0, N) * rng.choice([-1.0, 1.0], N)
            cols[f"qd{j + 1}"] = cols[f"qd{j + 1}"] * scale
        q, qd, qdd = (
            np.column_stack([cols[f"{g}{j + 1}"] for j in range(6)]) for g in ("q", "qd", "qdd")
        )
        tau = rnea.inverse_dynamics(model, q, qd, qdd)
        for table in (frame(cols), pa.table(cols)):
            out = rnea.torques(model, table)
            got = np.column_stack([values(out, f"tau{j + 1}") for j in range(6)])
            np.testing.assert_array_equal(got, tau)
    assert taken == [True] * 6


def test_every_instruction_set_reads_the_columns_alike(taken):
    """The column drivers (staging, scan, stores) give the same bits on every instruction
    set the CPU runs, and the job's."""
    from rnea.kernel import _core

    model = rnea.load_robot("panda")
    cols = trajectory(model, 203)
    df = frame(cols)
    ref = {
        name: by_job(fn, model, df, **kw) for name, (fn, kw) in CALLS.items() if "kin" not in name
    }
    chosen = _core.isa()
    try:
        for isa in _core.isas():
            assert _core._use_isa(isa)
            for name, out in ref.items():
                fn, kw = CALLS[name]
                kw = {k: v for k, v in kw.items() if k != "frames"}
                assert_same(fn(model, df, **kw), out)
    finally:
        _core._use_isa(chosen)
    assert all(taken)
    assert "threads" in _same_failure(rnea.torques, model, df, threads=0)


def test_tip_wrench_columns(taken):
    """ftip_mx..ftip_fz columns: the tip wrench of each row where a command reads it, and
    checked where it only reads them (gravity, mass-matrix): the job's bits and errors."""
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 300)
    rng = np.random.default_rng(5)
    for c in ("mx", "my", "mz", "fx", "fy", "fz"):
        cols[f"ftip_{c}"] = rng.normal(size=300)
    for table in (frame(cols), pa.table(cols)):
        for name in ("torques", "tip_forces", "forward", "gravity", "mass_matrix"):
            fn, kw = CALLS[name]
            assert_same(fn(model, table, **kw), by_job(fn, model, table, **kw))
    assert taken == [True] * 10
    q, qd, qdd = (
        np.column_stack([cols[f"{g}{j + 1}"] for j in range(6)]) for g in ("q", "qd", "qdd")
    )
    ftip = np.column_stack([cols[f"ftip_{c}"] for c in ("mx", "my", "mz", "fx", "fy", "fz")])
    out = rnea.torques(model, frame(cols))
    np.testing.assert_array_equal(
        out.to_numpy()[:, 1:], rnea.inverse_dynamics(model, q, qd, qdd, ftip)
    )
    bad = frame(cols)
    bad.loc[bad.index[4], "ftip_fz"] = np.inf
    assert "ftip_fz" in _same_failure(rnea.gravity_table, model, bad)


def test_keywords_a_command_does_not_take_are_the_jobs_errors(taken):
    model = rnea.load_robot("ur5")
    df = frame(trajectory(model, 50))
    for fn, kw in (
        (rnea.gravity_table, {"ftip": FTIP}),
        (rnea.mass_matrix_table, {"frames": ["base"]}),
        (rnea.bias_table, {"no_such_option": 1}),
    ):
        with pytest.raises(TypeError) as direct:
            fn(model, df, **kw)
        with pytest.raises(TypeError) as job:
            by_job(fn, model, df, **kw)
        assert str(direct.value) == str(job.value)
    assert not any(taken)


@pytest.mark.skipif(pl is None, reason="polars is not installed")
def test_polars_columns_are_read_where_they_lie(taken):
    """A polars column of one chunk is read from polars' own buffer (no copy, no Arrow
    table made), a chunked one by its chunks; a null is the job's error."""
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 300)
    df = pl.DataFrame(cols)
    views = frames._segments(df, "polars")[2](["t", "q1", "qdd6"])
    assert len(views) == 1
    for name, view in views[0][2].items():
        assert np.shares_memory(view, df.get_column(name).to_numpy())
    chunked = KINDS["polars-chunked"](cols)
    assert chunked.n_chunks() == 3
    assert [(a, b) for a, b, _ in frames._segments(chunked, "polars")[2](["q1"])] == [
        (0, 250),
        (250, 251),
        (251, 300),
    ]
    nulls = df.with_columns(q1=pl.when(pl.int_range(pl.len()) == 5).then(None).otherwise("q1"))
    assert "missing value" in _same_failure(rnea.mass_matrix_table, model, nulls)
    assert "missing value" in _same_failure(rnea.torques, model, nulls)
    ints = df.with_columns(pl.col("q4").cast(pl.Int64))  # a column the job converts
    assert_same(rnea.torques(model, ints), by_job(rnea.torques, model, ints))
    rows = pl.Series("q2", np.column_stack([cols["q2"], cols["q2"]]), pl.Array(pl.Float64, 2))
    arrays = df.with_columns(rows)  # float64 views of two values a row: not a column of reals
    assert _same_failure(rnea.torques, model, arrays)
    assert taken.count(True) == 0


def test_what_the_direct_path_keeps_between_calls_is_never_stale(taken):
    """The header's plan, the options and a DataFrame's column names are kept for the
    next call: a frame whose columns were renamed or replaced, another thread count, and
    an output's Index changed by its user all give what a first call gives."""
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 200)
    df = frame(cols)
    first = rnea.torques(model, df, threads=1)
    first.columns.name = "changed by the user"
    again = rnea.torques(model, df, threads=1)
    assert again.columns.name is None
    assert_same(again, by_job(rnea.torques, model, df, threads=1))
    with pytest.raises(rnea.RneaError, match="threads must be a whole number"):
        rnea.torques(model, df, threads=True)  # True is not the 1 of the call before
    renamed = df.rename(columns={"qdd2": "acc2"})
    assert "qdd2" in _same_failure(rnea.torques, model, renamed)
    df.columns = [c.replace("qdd", "a") for c in df.columns]  # in place: a new Index
    assert "qdd1" in _same_failure(rnea.torques, model, df)
    df.columns = list(cols)
    assert_same(rnea.torques(model, df), first.rename_axis(columns=None))


def test_a_whole_first_row_is_not_whole_angles(taken):
    """Angles that start at whole numbers (a trajectory from q = 0) but move on in
    fractions are radians: the direct path takes them, with the job's bits."""
    model = rnea.load_robot("ur5")
    cols = trajectory(model, 300)
    for j in range(1, 7):
        cols[f"q{j}"][0] = 0.0
    df = frame(cols)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = rnea.torques(model, df)
    assert taken == [True]
    assert_same(out, by_job(rnea.torques, model, df))
