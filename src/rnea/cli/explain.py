"""``rnea explain``: one row of the recursion term by term, or the torques in closed form."""

import click

from .options import (
    columns_option,
    contact_model_options,
    debug_option,
    fail,
    ftip_option,
    handle_errors,
    ignore_extra_option,
    load_model,
    load_option,
    robot_argument,
)


@click.command()
@robot_argument
@click.argument("trajectory", metavar="[TRAJ]", required=False)
@click.option(
    "--row",
    "-r",
    type=int,
    default=None,
    metavar="K",
    help="The data row of TRAJ to explain, counting from 1 (as in error messages).",
)
@click.option(
    "--q",
    "q_text",
    metavar="Q1,Q2,...",
    default=None,
    help="Joint positions instead of a TRAJ row (rad or m), comma-separated: the "
    "independent joints' (a mimic joint has none), a ball joint's as its unit quaternion "
    "qw,qx,qy,qz.",
)
@click.option(
    "--qd",
    "qd_text",
    metavar="QD1,...",
    default=None,
    help="Joint velocities (rad/s or m/s); a ball joint's wx,wy,wz (the child's angular "
    "velocity in the child frame); default 0.",
)
@click.option(
    "--qdd",
    "qdd_text",
    metavar="QDD1,...",
    default=None,
    help="Joint accelerations (rad/s^2 or m/s^2); default 0.",
)
@ftip_option
@load_option
@click.option(
    "--contact",
    "contacts",
    multiple=True,
    metavar="NAME=LINK[:x,y,z]",
    help="A floating base's contact, as rnea torques takes it, solved for the row (every "
    "contact active; --load columns measured): each one's wrench, its term on its link "
    "and its share of every torque are shown. Repeatable.",
)
@click.option(
    "--external-loads",
    type=click.Path(dir_okay=False),
    default=None,
    metavar="LOADS.xml",
    help="An OpenSim ExternalLoads file, as rnea torques takes it: each ExternalForce at "
    "the row's time is a load, shown with its term on its link.",
)
@contact_model_options
@click.option(
    "--precision",
    type=click.IntRange(1, 17),
    default=6,
    show_default=True,
    metavar="N",
    help="Significant digits printed (17: exactly the dumped values).",
)
@click.option(
    "--symbolic",
    is_flag=True,
    help="Print the torques in closed form in q, qd, qdd and the YAML's parameters "
    "(needs sympy: pip install 'rnea[symbolic]').",
)
@click.option("--latex", is_flag=True, help="With --symbolic: print LaTeX (an aligned block).")
@columns_option
@ignore_extra_option
@debug_option
@handle_errors
def explain(
    robot,
    trajectory,
    row,
    q_text,
    qd_text,
    qdd_text,
    ftip,
    loads,
    contacts,
    external_loads,
    point,
    sole,
    mu,
    precision,
    symbolic,
    latex,
    debug,
    options,
):
    """Walk the Newton-Euler recursion for one row, every term of every equation shown.

    Either a row of a trajectory table (`rnea explain ROBOT TRAJ --row K`) or values on the
    command line (`rnea explain ROBOT --q 0.1,0.2 --qd 0,1 --qdd 1,0`). The numbers are
    those that `rnea torques --dump-dir` writes for that row.

    With --symbolic (no TRAJ): the closed-form torques of ROBOT, grouped as M(q) qdd +
    velocity products + gravity, with its `parameters:` kept as symbols (exact, simplified),
    else in the model's floats. Bounded: past 100000 terms or 60 s of CPU time, a one-line
    error (up to about 7 joints with axes along their frames' axes, 4 in general).

    A floating base: TRAJ's base columns give the base's pose, twist and derivative; the
    base is link 0 (its twist and acceleration start the forward pass) and its wrench
    balance, the residual base_mx..base_fz in {b}, ends the backward pass.
    """
    from rnea.jobs.table import check_ftip

    ftip = check_ftip(ftip, flag=False)
    if symbolic:
        from rnea.jobs.table import refuse_floating

        # The closed form is written for a fixed base; mimic joints are substituted.
        numeric = load_model(robot, options)
        refuse_floating(numeric, "explain --symbolic")
        if numeric.coordinates.balls:
            fail(
                f"--symbolic does not take ball joints ({numeric.name} has "
                f"{', '.join(b.name for b in numeric.coordinates.balls)}): explain a row "
                "instead (--q with the quaternion)"
            )
        given = (trajectory, row is not None, q_text, qd_text, qdd_text, loads, contacts)
        if any(given) or external_loads:
            fail(
                "--symbolic takes no TRAJ, --row, --load or --q/--qd/--qdd: it prints the torques "
                "for all q, qd, qdd"
            )
        if options.robot.edits:
            fail("--gravity and --payload are not handled by --symbolic yet")
        from rnea.explain import symbolic as sym
        from rnea.io.progress import Progress

        sm = sym.load(robot, **options.robot.urdf)
        with Progress("rnea explain --symbolic") as bar:  # on a terminal, after a second
            r, taus = sym.torques(sm, ftip=ftip, progress=bar.update)
            mimic = None if numeric.coordinates.trivial else sym.mimic_torques(r, taus)
            text = sym.format_torques(r, taus, latex=latex, mimic=mimic)
        click.echo(text, nl=False)
        return
    if latex:
        fail("--latex goes with --symbolic")
    from rnea.explain.explain import explain_row, format_explanation, parse_vector, read_row
    from rnea.jobs.table import joint_count

    model = load_model(robot, options)
    coords = model.coordinates
    # The row's size: its coordinates (a mimic joint has none, a ball 4 positions and 3
    # velocities), else one per joint.
    joints = joint_count(model) + ("" if coords.trivial else f", {model.n} kernel joints")
    inline = q_text is not None or qd_text is not None or qdd_text is not None
    if trajectory is not None and inline:
        fail("give either TRAJ with --row K or --q/--qd/--qdd, not both")
    if trajectory is not None:
        if row is None:
            fail("which row of TRAJ? give --row K (data rows count from 1)")
        r = read_row(
            model, trajectory, row, options.columns, ignore_extra=options.ignore_extra, loads=loads
        )
        q, qd, qdd = r.q, r.qd, r.qdd
        f = r.ftip if r.ftip is not None else ftip
        when = f", {r.time_name} = {r.t:g} s" if r.t is not None else ""
        title = f"rnea explain: {model.name} ({joints}), row {row} of {r.source}{when}"
        terms, base = r.loads, r.base
        if external_loads is not None:
            from rnea.explain.explain import external_load_terms

            terms = terms + external_load_terms(model, external_loads, r.t, q, base)
    elif inline:
        if row is not None:
            fail("--row needs a TRAJ file")
        if q_text is None:
            fail("--qd/--qdd need --q too")
        if model.floating:
            fail(
                f"{model.name} has a floating base: give a TRAJ row (--row K), which holds "
                "the base's pose, twist and its derivative"
            )
        nq, nv = (model.n, model.n) if coords.trivial else (coords.nq, coords.nv)
        per = ("one per joint",) * 2
        if not coords.trivial:
            per = tuple(
                f"one per independent joint{', a ball joint ' + b if coords.balls else ''}"
                for b in ("its qw,qx,qy,qz", "its wx,wy,wz")
            )
        zeros = ",".join(["0"] * nv)
        q = parse_vector(q_text, nq, "--q", model.name, per[0])
        qd = parse_vector(qd_text if qd_text is not None else zeros, nv, "--qd", model.name, per[1])
        qdd = parse_vector(
            qdd_text if qdd_text is not None else zeros, nv, "--qdd", model.name, per[1]
        )
        for b in coords.balls:
            from rnea.jobs.table import QUATERNION_TOLERANCE

            norm = float(sum(x * x for x in q[b.q0 : b.q0 + 4]) ** 0.5)
            if not abs(norm - 1.0) <= QUATERNION_TOLERANCE:
                fail(
                    f"--q: ball joint {b.name}'s quaternion (numbers {b.q0 + 1}..{b.q0 + 4}) "
                    f"has norm {norm:.9g}, not 1 (to 1e-6)"
                )
        if loads:
            fail("--load reads its columns from a TRAJ row (give TRAJ --row K)")
        if contacts:
            fail("--contact is for a floating base's TRAJ row (give TRAJ --row K)")
        if external_loads:
            fail("--external-loads are taken at a TRAJ row's time (give TRAJ --row K)")
        f, terms, base = ftip, (), None
        title = f"rnea explain: {model.name} ({joints}), q, qd, qdd as given"
    else:
        fail("nothing to explain: give TRAJ --row K, or --q (with --qd, --qdd), or --symbolic")
    from rnea.jobs.contacts import setup

    plan = setup(contacts, point=point, mu=mu, sole=sole)
    if plan is None:
        ex = explain_row(model, q, qd, qdd, f, terms, base)
    else:
        import dataclasses

        from rnea.explain.explain import contact_loads

        more, found, explained = contact_loads(model, q, qd, qdd, f, terms, base, plan.contacts)
        ex = explain_row(model, q, qd, qdd, f, terms + more, base)
        ex = dataclasses.replace(ex, contacts=found, contacts_ok=explained)
    click.echo(format_explanation(ex, precision, title), nl=False)
