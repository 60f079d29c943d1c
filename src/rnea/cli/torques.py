"""``rnea torques``: joint torques for every row of a trajectory."""

import dataclasses
import os
import sys

import click

from .options import (
    WARNED,
    contact_model_options,
    derive_options,
    echo_said,
    fail,
    flag,
    ftip_option,
    handle_errors,
    in_flags,
    load_model,
    load_option,
    robot_argument,
    table_options,
)


@click.command()
@robot_argument
@click.argument("trajectory", metavar="TRAJ...", nargs=-1)
@click.option(
    "--dump-dir",
    type=click.Path(file_okay=False),
    default=None,
    metavar="DIR",
    help="Also write twists.csv, accelerations.csv, wrenches.csv and transforms.csv "
    "(every link, every row), and joint_torques.csv (the rigid-body, armature "
    "and friction parts of each torque), to DIR.",
)
@click.option(
    "--out-dir",
    type=click.Path(file_okay=False),
    default=None,
    metavar="DIR",
    help="Batch mode: write each TRAJ's table under DIR with the same name (a "
    "directory TRAJ is walked, its tree mirrored); with --dump-dir, a "
    "sub-directory per input there.",
)
@click.option(
    "-j",
    "--jobs",
    type=click.IntRange(min=1),
    default=None,
    metavar="N",
    help="Batch mode: worker processes (default: one per core).",
)
@click.option(
    "--force", is_flag=True, help="Batch mode: redo files whose outputs are newer than their input."
)
@click.option(
    "--scheduler",
    default=None,
    metavar="tcp://HOST:PORT",
    help="Batch mode: run on this Dask scheduler (needs rnea[dask]; workers must "
    "see the same paths).",
)
@derive_options
@click.option(
    "--topic",
    default="/joint_states",
    show_default=True,
    metavar="TOPIC",
    help="A ROS bag as TRAJ (.bag, .mcap, .db3 or a ROS 2 bag directory): the "
    "sensor_msgs/JointState topic read (as `rnea import-bag` does).",
)
@click.option(
    "--mimic-torques",
    is_flag=True,
    help="Also each mimic joint's own torque, a column tau_NAME per mimic joint (a "
    "master's tau already includes its mimics').",
)
@click.option(
    "--actuated",
    default=None,
    metavar="J1,J2,...",
    help="A robot with closed loops (loops: in its YAML, or an MJCF's equality connect "
    "and weld): the joints whose torques are written, tau_NAME each (default: its "
    "actuated: list, else its independent joints).",
)
@ftip_option
@load_option
@click.option(
    "--external-loads",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="LOADS.xml",
    help="An OpenSim ExternalLoads file: its ExternalForces (applied_to_body, "
    "force/point_expressed_in_body, force/point/torque_identifier) and their datafile "
    ".mot (ground reaction forces) as measured loads, taken at the rows' times "
    "(interpolated linearly between the file's samples), added to any --load.",
)
@click.option(
    "--contact",
    "contacts",
    multiple=True,
    metavar="NAME=LINK[:x,y,z]",
    help="A floating base's contact NAME on link (or frame) LINK, at x,y,z in its frame "
    "(m; default its origin): per row, the wrench it supplies so that the contacts explain "
    "the base residual, written as NAME_fx..NAME_fz (NAME_mx..mz too unless a --point) in "
    "{0} after base_mx..base_fz, then tau with those wrenches, residual_mx..residual_fz "
    "and contact_ok. Free (a 6-D wrench) unless --point or --sole. Active per row from "
    "columns NAME_active (0/1), else by --contact-height and --contact-speed. Repeatable.",
)
@contact_model_options
@click.option(
    "--weights",
    multiple=True,
    metavar="NAME=W",
    help="The weight of a contact's wrench in the norm minimised (default 1): a heavier "
    "contact carries less. Repeatable.",
)
@click.option(
    "--contact-height",
    type=float,
    default=None,
    metavar="H",
    help="Without NAME_active columns: a contact is active where its point is at most H "
    "above z = 0 in {0} (m; default 0.02) ...",
)
@click.option(
    "--contact-speed",
    type=float,
    default=None,
    metavar="S",
    help="... and at most S fast in {0} (m/s; default 0.1).",
)
@table_options
@handle_errors
def torques(
    robot,
    trajectory,
    dump_dir,
    out_dir,
    jobs,
    force,
    scheduler,
    topic,
    mimic_torques,
    actuated,
    ftip,
    loads,
    external_loads,
    contacts,
    point,
    mu,
    sole,
    weights,
    contact_height,
    contact_speed,
    output,
    debug,
    options,
):
    """Joint torques tau1..taun for each row (q, qd, qdd) of TRAJ.

    ROBOT is a built-in robot's name (see `rnea robots`) or a YAML/URDF file. TRAJ is a CSV
    or Parquet table with columns q1..qn, qd1..qdn, qdd1..qddn (any order; a time column
    t or time is copied through); - or nothing reads stdin. Several TRAJs, or a directory,
    need --out-dir. Mimic joints have no columns (their master's tau includes them); a ball
    joint NAME has NAME_qw..qz, NAME_wx..wz, NAME_dwx..dwz in and NAME_mx..mz out. A robot
    with closed loops (loops: in its YAML) reads its independent joints' columns and writes
    tau_NAME per actuated joint, each loop's wrench loop_NAME_.. and a singular column.
    """
    from rnea.jobs.torques import torques as run

    plan = None
    if contacts or point or mu or sole or weights:
        from rnea.jobs.contacts import setup  # the solver's modules only for contacts

        plan = setup(
            contacts, point=point, mu=mu, sole=sole, weights=weights,
            contact_height=contact_height, contact_speed=contact_speed,
        )  # fmt: skip
    model = load_model(robot, options)
    if model.loops is not None or actuated is not None:
        given = dict(out_dir=out_dir, dump_dir=dump_dir, ftip=ftip, loads=loads, jobs=jobs)
        given["external_loads"] = external_loads
        given["contacts"] = plan
        given.update(mimic_torques=mimic_torques, scheduler=scheduler)
        return _closed_loops(model, trajectory, output, actuated, options, given)
    base_velocity = options.base_velocity  # --base-velocity, as every table command
    how = options.derive  # --derive and its options (None without)
    from rnea.io.reader import is_bag

    if (out_dir is not None or len(trajectory) > 1) and any(map(is_bag, trajectory)):
        fail(
            f"{next(filter(is_bag, trajectory))}: a ROS bag is read as one TRAJ (with -o "
            "FILE); for a batch, convert the bags with `rnea import-bag` first"
        )
    if out_dir is not None:
        if external_loads is not None:
            fail("--external-loads is for one TRAJ (with -o FILE), not --out-dir batches yet")
        if plan is not None:
            fail("--contact is for one TRAJ (with -o FILE), not --out-dir batches yet")
        if output != "-":
            fail("-o/--output is for one TRAJ; with --out-dir outputs are named after inputs")
        from rnea.jobs.plan import Options, Robot
        from rnea.jobs.pool import run as run_batch
        from rnea.jobs.table import check_ftip

        check_ftip(ftip, options.allow_nonfinite)  # once, not once per file
        from rnea.io.loads import resolve

        if base_velocity != "body" and not model.floating:
            fail(f"--base-velocity is for a floating base; {model.name} has a fixed one")
        batch = Options(
            options.columns,
            ftip,
            options.precision,
            options.allow_nonfinite,
            options.threads,
            how,
            options.ignore_extra,
            resolve(loads, model),
            base_velocity,
            options,
            words=tuple((p, flag(p)) for p in WARNED),
            mimic_torques=mimic_torques,
        )
        robot = dataclasses.replace(
            Robot.load(robot, **options.robot.urdf), edits=options.robot.edits
        )
        _report(
            run_batch(
                robot,
                trajectory,
                out_dir,
                dump_dir=dump_dir,
                options=batch,
                jobs=jobs,
                force=force,
                scheduler=scheduler,
                progress=_progress(),
            )
        )
        return
    trajectory = trajectory or ("-",)
    if len(trajectory) == 1 and is_bag(trajectory[0]):
        from rnea.io.bags import BagInput
        from rnea.jobs.table import scalar_joints

        joints = scalar_joints(model, "torques")[0]  # a mimic joint has no column
        trajectory = (
            BagInput(trajectory[0], joints, topic, allow_nonfinite=options.allow_nonfinite),
        )
    if len(trajectory) > 1:
        fail(
            f"{len(trajectory)} inputs given: several inputs need --out-dir DIR "
            "(or one TRAJ with -o FILE)"
        )
    if trajectory[0] != "-" and os.path.isdir(trajectory[0]) and not is_bag(trajectory[0]):
        fail(
            f"{trajectory[0]}: is a directory: give --out-dir DIR to process the files in "
            "it, or a trajectory file"
        )
    if jobs or force or scheduler:
        fail("-j/--jobs, --force and --scheduler need --out-dir DIR")
    (trajectory,) = trajectory
    done = run(
        model,
        trajectory,
        output,
        dump_dir=dump_dir,
        ftip=ftip,
        loads=loads,
        external_loads=external_loads,
        contacts=plan,
        base_velocity=base_velocity,
        mimic_torques=mimic_torques,
        options=options,
    )
    echo_said(trajectory, done.warnings)
    if done.residual:
        from rnea.jobs.torques import residual_line

        click.echo(residual_line(done.residual), err=True)


def _closed_loops(model, trajectory, output, actuated, options, given):
    """A robot with closed loops: the independent joints' columns in, the actuated joints'
    torques and the loop wrenches out (rnea.jobs.loops)."""
    from rnea.jobs.loops import loop_torques

    if model.loops is None:
        fail(f"--actuated is for a robot with closed loops; {model.name} has none")
    other = ("out_dir", "dump_dir", "loads", "external_loads", "mimic_torques", "jobs")
    other += ("scheduler", "contacts")
    taken = [k for k in other if given[k]]
    if taken:
        fail(f"{flag(taken[0])} is not for a robot with closed loops ({model.name}) yet")
    trajectory = trajectory or ("-",)
    if len(trajectory) > 1:
        fail("a robot with closed loops takes one TRAJ (with -o FILE)")
    names = None if actuated is None else [a.strip() for a in actuated.split(",")]
    said: list = []
    loop_torques(
        model, trajectory[0], output, actuated=names, ftip=given["ftip"], warnings=said,
        options=options,
    )  # fmt: skip
    echo_said(trajectory[0], said)


def _progress():
    """A callback drawing a bar over files on stderr, or None when stderr is no terminal."""
    if not sys.stderr.isatty():
        return None
    bars = []

    def advance(result, total):
        if not bars:
            bars.append(
                click.progressbar(
                    length=total,
                    label="rnea",
                    file=sys.stderr,
                    show_pos=True,
                    item_show_func=lambda name: name,
                )
            )
        bars[0].update(1, result.job.name)
        if bars[0].pos >= total:
            bars[0].render_finish()

    return advance


def _report(summary):
    """Each failure's one-line error, a floating base's residual line per file done, then
    the summary; exit 1 if any file failed."""
    for r in summary.failed:
        click.echo(f"rnea: error: {in_flags(r.error)}", err=True)
    for line in summary.residual_lines():
        click.echo(line, err=True)
    click.echo(in_flags(summary.line()), err=True)
    if summary.failed:
        sys.exit(1)
