"""``rnea import-bag``: a ROS bag's sensor_msgs/JointState messages as a trajectory table."""

import click

from .options import (
    allow_nan_option,
    debug_option,
    handle_errors,
    in_flags,
    load_model,
    precision_option,
    urdf_options,
)


@click.command("import-bag")
@click.argument("bag", metavar="BAG")
@click.option(
    "--topic",
    default="/joint_states",
    show_default=True,
    metavar="TOPIC",
    help="The sensor_msgs/JointState topic to read.",
)
@click.option(
    "--robot",
    "-r",
    required=True,
    metavar="ROBOT",
    help="The robot whose joints (by name, in its order) become q1..qn.",
)
@urdf_options
@click.option(
    "-o",
    "--output",
    default="-",
    metavar="FILE",
    show_default=True,
    help="Output table (.csv, .csv.gz or .parquet); - for stdout (CSV).",
)
@click.option(
    "--merge-tolerance",
    type=float,
    default=5e-4,
    show_default=True,
    metavar="SECONDS",
    help="Merge messages that carry subsets of the joints into one row when they "
    "lie within SECONDS of the row's first message.",
)
@click.option(
    "--absolute-time",
    is_flag=True,
    help="Write t as the stamps' own time (s since 1970 for ROS time) instead of "
    "the time since the first row.",
)
@precision_option
@allow_nan_option
@debug_option
@handle_errors
def import_bag(
    bag,
    topic,
    robot,
    output,
    merge_tolerance,
    absolute_time,
    debug,
    options,
):
    """The joint states of BAG on TOPIC as a table: t, q1..qn, and qd1..qdn and
    tau_meas1..n when the bag has velocities and efforts.

    BAG is a ROS 1 .bag, a ROS 2 bag directory (sqlite3 .db3 or MCAP, with metadata.yaml) or
    an .mcap file (needs rnea[ros]). Joints are matched by name to ROBOT's; t is the header
    stamp (the bag's receive time where a stamp is zero). Duplicates, out-of-order
    stamps, gaps, rows left incomplete and joints the robot has not are each reported in
    one line on stderr.

    A ROBOT with mimic joints: the columns are its independent joints' (a mimic joint the
    bag names is left out, said so). Ball joints are refused: a JointState message has no
    quaternion.
    """
    from rnea.errors import RneaError, visible
    from rnea.io.bags import read_bag, write_table
    from rnea.io.outputs import check_distinct_paths
    from rnea.jobs.table import scalar_joints

    model = load_model(robot, options)
    coords = model.coordinates
    if coords.balls:
        shown = ", ".join(b.name for b in coords.balls[:4]) + (
            ", ..." if len(coords.balls) > 4 else ""
        )
        raise RneaError(
            f"rnea import-bag does not take ball joints ({model.name} has {shown}): a "
            "sensor_msgs/JointState holds one position per joint name, not a quaternion",
            model.source or None,
        )
    check_distinct_paths([bag], [output])
    table = read_bag(
        bag,
        scalar_joints(model, "import-bag")[0],  # a mimic joint has no column
        topic=topic,
        merge_tolerance=merge_tolerance,
        allow_nonfinite=options.allow_nonfinite,
        absolute=absolute_time,
        followers=[model.joint_names[m.joint] for m in coords.mimics],
    )
    for line in table.notes:
        click.echo(visible(f"rnea: warning: {bag}: {in_flags(line)}"), err=True)
    write_table(table, output, options.precision)
