"""Options shared by the commands, and the one place where errors become one stderr line."""

from __future__ import annotations

import contextlib
import dataclasses
import errno
import functools
import os
import signal
import sys
import threading
import warnings

import click

from rnea.errors import RneaError, RneaWarning, Terminated, visible, warning_line


def fail(message: str, code: int = 1):
    """Print ``rnea: error: message`` on stderr and exit with ``code``.

    One line: white space runs become one space, and any other control character (from a
    file's header, cell or name) is shown as an escape, never sent raw to the terminal."""
    text = " ".join(str(message).split())
    if not text.isprintable():
        text = "".join(
            ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii") for ch in text
        )
    click.echo(f"rnea: error: {text}", err=True)
    sys.exit(code)


#: Signals that end a run as Ctrl-C does (clean-up included), with exit status 128 + number.
TERMINATING = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))


@contextlib.contextmanager
def _signals_raise():
    """SIGTERM and SIGHUP raise :class:`Terminated` in the main thread while the command
    runs, so that its temporary files go as on Ctrl-C (their default ends the process at
    once, leaving them)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handler(signum, frame):
        # A second signal during the clean-up must not cut it short.
        for s in (*TERMINATING, signal.SIGINT):
            signal.signal(s, signal.SIG_IGN)
        raise Terminated(signum)

    old = {s: signal.signal(s, handler) for s in TERMINATING}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
            signal.signal(signal.SIGINT, signal.default_int_handler)


#: The library arguments whose command-line flag is not ``--`` + the name with dashes.
FLAGS = {
    "allow_nonfinite": "--allow-nan",
    "loads": "--load",
    "contacts": "--contact",
    "f_base": "--base-frequency",
}
#: Per command, the arguments whose flag differs there (``rnea excite --q-limits``).
COMMAND_FLAGS: dict[str, dict[str, str]] = {
    "excite": {"q": "--q-limits", "qd": "--qd-limits", "qdd": "--qdd-limits"},
    "derive": {"joint_names": "--robot ROBOT"},
    "simulate": {"twist0": "--base-twist0"},
    "validate": {"plot_dir": "rnea validate --plot"},
}


#: The library arguments the jobs' warnings (:class:`rnea.errors.RneaWarning`) may name.
WARNED = ("degrees",)


def flag(param: str, command: str | None = None) -> str:
    """The command-line flag of the library argument ``param`` (``time_unit`` ->
    ``--time-unit``), as ``command`` spells it."""
    own = COMMAND_FLAGS.get(command or "", {})
    return own.get(param) or FLAGS.get(param) or "--" + param.replace("_", "-")


def in_flags(said, ctx=None):
    """An error (:class:`RneaError`) or a warning's text as the command line says it: the
    library arguments it names (its ``params``) become the running command's flags
    (:data:`FLAGS`). Plain text stays as it is."""
    if not hasattr(said, "reworded"):
        return said
    ctx = ctx or click.get_current_context(silent=True)
    command = ctx.info_name if ctx is not None else None
    return said.reworded(lambda p: flag(p, command))


def _where_inputs(used=()) -> str:
    """ "NAME: " of the inputs open now, else of those the command opened (``used``)."""
    from rnea.io.reader import open_inputs

    names = list(dict.fromkeys(open_inputs or used))
    return f"{', '.join(names)}: " if names else ""


def _debug_requested(ctx) -> bool:
    while ctx is not None:
        if ctx.params.get("debug"):
            return True
        ctx = ctx.parent
    return os.environ.get("RNEA_DEBUG", "") not in ("", "0")


def handle_errors(f):
    """Turn user errors into one line and exit 1; --debug shows the traceback instead.

    A closed stdout (``rnea torques ... | head``) ends quietly; Ctrl-C exits 130. Output
    files are atomic (see rnea.io.outputs), so neither leaves a partial file behind.
    """

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        from rnea.io import reader

        ctx = click.get_current_context()
        outer, used = reader.used_inputs, []
        reader.used_inputs = used
        try:
            from rnea.io.outputs import inputs_scope

            with warnings.catch_warnings(), _signals_raise(), inputs_scope():
                # NaN or infinity let through (--allow-nan), or an overflow, shows in the
                # output table; numpy's "invalid value encountered" lines would only bury it.
                warnings.filterwarnings("ignore", r".* encountered in ", RuntimeWarning)
                warnings.simplefilter("always", RneaWarning)
                warnings.showwarning = _show_warning(warnings.showwarning, ctx)
                return f(*args, **gathered(ctx, kwargs))
        except RneaError as exc:
            if _debug_requested(ctx):
                raise
            fail(str(in_flags(exc, ctx)))
        except BrokenPipeError:
            _quiet_broken_pipe()
        except Terminated as exc:
            click.echo(f"rnea: terminated by {signal.Signals(exc.signum).name}", err=True)
            sys.exit(128 + exc.signum)
        except KeyboardInterrupt:
            click.echo("rnea: interrupted", err=True)
            sys.exit(130)
        except MemoryError:
            if _debug_requested(ctx):
                raise
            fail(f"{_where_inputs(used)}out of memory")
        except OSError as exc:
            # The system refused (disk full, permission denied while writing): still one line.
            if _debug_requested(ctx):
                raise
            place = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            if not place and exc.errno == errno.ENOSPC:  # only stdout writes unnamed
                place = "<stdout>: "
            fail(f"{place}{exc.strerror or exc}")
        finally:
            reader.used_inputs = outer

    return wrapper


def _show_warning(other, ctx):
    """A ``warnings.showwarning`` that prints an :class:`RneaWarning` as one
    ``rnea: warning:`` line in the command's words, and hands on any other."""

    def show(message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, RneaWarning):
            return other(message, category, filename, lineno, file, line)
        text = message.args[0] if message.args else str(message)
        command = ctx.info_name if ctx is not None else None
        click.echo(warning_line(text, lambda p: flag(p, command)), err=True)
        sys.stderr.flush()

    return show


def _quiet_broken_pipe():
    # Python would print a second BrokenPipeError when flushing stdout at exit.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
    sys.exit(0)


class _Field(click.Option):
    """An option that goes into the command's options object (:func:`gathered`), not to the
    command as a parameter of its own: ``part`` "table" (a field of
    :class:`rnea.jobs.table.TableOptions`), "carried" (one under another name,
    :data:`_CARRIED`) or "robot" (of :class:`rnea.jobs.table.RobotOptions`)."""

    def __init__(self, *args, part: str, **kwargs):
        super().__init__(*args, **kwargs)
        self.part = part


def _field(part: str):
    return functools.partial(click.option, cls=_Field, part=part)


#: The shared options' parameters and the fields of the options object that carry them.
_CARRIED = {
    "columns": "columns",
    "precision": "precision",
    "threads": "threads",
    "ignore_extra": "ignore_extra",
    "allow_nan": "allow_nonfinite",
}


def gathered(ctx, kwargs: dict) -> dict:
    """The command's keyword arguments with its :class:`_Field` options taken out and made
    one :class:`rnea.jobs.table.TableOptions`, ``options`` (with the column map, precision,
    threads and table checks the command was given, and the robot's loading choices)."""
    fields = [p for p in ctx.command.params if isinstance(p, _Field)]
    if not fields:
        return kwargs
    from rnea.jobs.table import RobotOptions, TableOptions

    kwargs = dict(kwargs)
    parts: dict = {"table": {}, "carried": {}, "robot": {}, "derive": {}}
    for p in fields:
        parts[p.part][p.name] = kwargs.pop(p.name)
    robot = parts["robot"]
    given = tuple(robot.pop("lock", ()) or ())
    named = [v for v in given if v != "*"]
    # A bare --lock (or --lock-off-chain) locks every joint off the chain base -> tip.
    bare = "*" in given or bool(robot.pop("lock_off_chain", False))
    lock = (True if not named else ("*", *named)) if bare else tuple(named)
    robot = {k: v for k, v in robot.items() if v is not None and v is not False}
    table = {k: v for k, v in parts["table"].items() if v is not None}
    carried = {
        _CARRIED[name]: v for name, v in parts["carried"].items() if v is not None and v != ()
    }
    if "columns" in carried:
        carried["columns"] = column_map(carried["columns"])
    options = TableOptions(
        **table,
        **carried,
        time_unit_given="time_unit" in table,
        robot=RobotOptions(**robot, lock=lock or False),
    )
    if parts["derive"]:
        options = dataclasses.replace(options, derive=derivation(parts["derive"], options))
    kwargs["options"] = options
    return kwargs


def load_model(spec: str, options):
    """The robot ``spec`` as the command's ``options`` make it (its ``robot``:
    :class:`rnea.jobs.table.RobotOptions`): a URDF's tip, lock, base and floating base, then
    any robot's gravity and payload; the robot file's warnings said on stderr."""
    from rnea import load_robot
    from rnea.io.outputs import note_input

    model = load_robot(spec, **options.robot.urdf)
    if os.path.isfile(str(spec)):
        note_input(spec)  # no output of the command may replace it, nor what it pulls in
    for w in model.warnings:  # names and paths escaped, as in errors
        click.echo(f"rnea: warning: {visible(f'{model.source}: {in_flags(w)}')}", err=True)
    return options.robot.edit(model)


_EDIT_OPTIONS = (
    _field("robot")(
        "--gravity",
        default=None,
        metavar="X,Y,Z",
        help="Gravity in {0}, m/s^2, instead of the robot's (0,0,-9.81 for most).",
    ),
    _field("robot")(
        "--payload",
        default=None,
        metavar="MASS[:X,Y,Z]",
        help="Add a point mass MASS (kg) to the tip link, at (X,Y,Z) in the "
        "end-effector frame {n+1} (m; default its origin).",
    ),
)


_DEGREES = _field("table")(
    "--degrees",
    is_flag=True,
    default=None,
    help="Angles of revolute joints in degrees, rates in deg/s and deg/s^2 "
    "(in and out; prismatic joints in m, torques in N m as always).",
)
_TIME_UNIT = _field("table")(
    "--time-unit",
    "time_unit",
    type=click.Choice(["s", "ms", "us", "ns"]),
    default=None,
    help="The time column's unit (default s): converted to seconds for "
    "--derive, --start/--end and simulate; written as it is.",
)
_START = _field("table")(
    "--start",
    type=float,
    default=None,
    metavar="T",
    help="Only the rows with t >= T (seconds, after --time-unit).",
)
_END = _field("table")(
    "--end",
    type=float,
    default=None,
    metavar="T",
    help="Only the rows with t <= T (seconds, after --time-unit).",
)
_EVERY = _field("table")(
    "--every",
    type=click.IntRange(min=1),
    default=None,
    metavar="K",
    help="Only every K-th row (the first, the K+1-th, ...; after --start/--end).",
)
_NAMES = _field("table")(
    "--names",
    type=click.Choice(["index", "joints"]),
    default=None,
    help="Per-joint output columns by index (tau1, default) or after the "
    "joints (tau_shoulder_pan_joint).",
)
#: The options every table command reads its units, range and output names by.
UNITS_OPTIONS = (_DEGREES, _TIME_UNIT, _START, _END, _EVERY, _NAMES)
#: The same without --time-unit, for a command with its own (``rnea derive``).
RANGE_OPTIONS = (_DEGREES, _START, _END, _EVERY, _NAMES)


def units_options(f, time_unit: bool = True):
    """--degrees, --time-unit, --start, --end, --every and --names, for the command's
    options object (:func:`gathered`; ``time_unit`` False: all but --time-unit)."""
    for option in reversed(UNITS_OPTIONS if time_unit else RANGE_OPTIONS):
        f = option(f)
    return f


debug_option = click.option(
    "--debug",
    "-v",
    "debug",
    is_flag=True,
    help="Show the full traceback on errors (for bug reports).",
)


_URDF_OPTIONS = (
    _field("robot")(
        "--tip",
        default=None,
        metavar="LINK",
        help="URDF robot: the link the end-effector frame {n+1} is fixed to, at its URDF "
        "frame: any link, one merged by a fixed joint (a frame, such as a sole) too "
        "(default: the child of the last movable joint in Pinocchio's order).",
    ),
    _field("robot")(
        "--lock",
        multiple=True,
        is_flag=False,
        flag_value="*",
        default=(),
        metavar="JOINT",
        help="URDF robot: hold JOINT at 0 and lump what it carries into its parent "
        "link (repeatable); --lock mimic holds every mimic joint and the "
        "joints they mimic; a bare --lock holds every joint off the chain "
        "base -> tip.",
    ),
    _field("robot")(
        "--lock-off-chain",
        is_flag=True,
        help="URDF robot: hold every joint off the chain base -> tip at 0 (the "
        "robot is that chain; as a bare --lock).",
    ),
    _field("robot")(
        "--base",
        default=None,
        metavar="LINK",
        help="URDF robot: the base link {0} (default: the root).",
    ),
    _field("robot")(
        "--floating",
        is_flag=True,
        help="URDF robot: the root link is a free (floating) base {b}, its pose and "
        "twist read from the base_* columns.",
    ),
)


def urdf_options(f):
    """--tip, --lock, --lock-off-chain, --base and --floating, for the command's options
    object (:func:`gathered`; :func:`load_model` loads by them)."""
    for option in reversed(_URDF_OPTIONS):
        f = option(f)
    return f


def robot_argument(f):
    """ROBOT, with the options that choose what a URDF robot becomes, and --gravity and
    --payload (see :func:`load_model`)."""
    for option in reversed(_EDIT_OPTIONS):
        f = option(f)
    return click.argument("robot", metavar="ROBOT")(urdf_options(f))


trajectory_argument = click.argument("trajectory", metavar="TRAJ", default="-")
output_option = click.option(
    "-o",
    "--output",
    default="-",
    metavar="FILE",
    show_default=True,
    help="Output table (.csv, .csv.gz, .parquet, or OpenSim's .sto or .mot); - for stdout.",
)
#: -o of an import command: the robot YAML it writes.
description_output_option = click.option(
    "-o",
    "--output",
    default="-",
    metavar="FILE",
    show_default=True,
    help="YAML file to write; - for stdout.",
)
columns_option = _field("carried")(
    "--columns",
    "-c",
    "columns",
    multiple=True,
    metavar="KEY=NAME",
    help="Map the file's column names: a template per group (q={joint}_pos, qd=vel_{i}, "
    "ftip=wrench_{c}), one column (q3=elbow), or the time column (t=stamp). Repeatable.",
)
ftip_option = click.option(
    "--ftip",
    nargs=6,
    type=float,
    default=None,
    metavar="MX MY MZ FX FY FZ",
    help="Constant wrench the end-effector applies TO the environment, in {n+1} (Modern "
    "Robotics' sense; a --load acts ON the robot), used when the table has no ftip_* "
    "columns.",
)
load_option = click.option(
    "--load",
    "loads",
    multiple=True,
    metavar="NAME=LINK",
    help="An external load NAME acting ON link LINK, or on the link a frame LINK is fixed "
    "to, at the frame's origin (a ground reaction pushes the foot up; "
    "F_tip is the opposite: what the end-effector applies to the environment), read per "
    "row from columns NAME_fx NAME_fy NAME_fz (N) and optionally NAME_mx NAME_my NAME_mz "
    "(a free moment, N m) and NAME_px NAME_py NAME_pz (where the force acts, m; default "
    "the link's origin {i}, or the frame's, at that row's q), all in the world frame {0}. "
    "Repeatable; loads on one link add.",
)
precision_option = _field("carried")(
    "--precision",
    type=click.IntRange(1, 17),
    default=None,
    metavar="N",
    help="Write N significant digits instead of the exact shortest round-trip form.",
)
allow_nan_option = _field("carried")(
    "--allow-nan", is_flag=True, help="Let NaN and infinite input values through."
)
threads_option = _field("carried")(
    "--threads",
    type=click.IntRange(min=1),
    default=None,
    metavar="N",
    help="Threads for the kernel (default: all cores).",
)


_BASE_VELOCITY = _field("table")(
    "--base-velocity",
    type=click.Choice(["body", "mujoco"]),
    default=None,
    help="Floating base: base_w*, base_v* (and base_d*) are the body twist in {b} and its "
    "derivative (body, the default), or a MuJoCo free joint's qvel and qacc: linear "
    "velocity of the base origin in the world, angular in the body (mujoco).",
)

ignore_extra_option = _field("carried")(
    "--ignore-extra",
    is_flag=True,
    help="Read a table with columns for joints past the robot's (q7 for 6 joints), which is "
    "otherwise an error.",
)


def table_options(f):
    """The options of every table-in, table-out command (with :data:`UNITS_OPTIONS`)."""
    for option in reversed(
        (
            output_option,
            columns_option,
            precision_option,
            allow_nan_option,
            threads_option,
            ignore_extra_option,
            *UNITS_OPTIONS,
            _BASE_VELOCITY,
            debug_option,
        )
    ):
        f = option(f)
    return f


def column_map(columns):
    from rnea.io.columns import ColumnMap

    return ColumnMap.parse(columns)


def write_description(d: dict, source: str, output: str, text: str | None = None):
    """The robot description ``d``, imported from ``source``, as YAML to ``output`` (``-``:
    stdout), atomically; checked first to load again as written. ``text``: the YAML of
    ``d`` when the importer writes its own (default: :func:`rnea.model.yaml_writer.to_yaml`)."""
    from rnea.io.outputs import atomic_path, check_distinct_paths
    from rnea.model import parse_yaml
    from rnea.model.yaml_writer import to_yaml

    text = to_yaml(d) if text is None else text
    parse_yaml(text, source)  # what we write must load as is
    if output == "-":
        click.echo(text, nl=False)
        return
    check_distinct_paths([source], [output])
    with atomic_path(output) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)


#: How the derivation's messages name its options (method, window, order, what, time
#: unit, how to say the stamps are seconds), per command (see
#: :class:`rnea.jobs.differentiate.Derivation`'s ``names``).
DERIVE_WORDS = {
    "derive": (
        "--method {}",
        "--window {}",
        "--order {}",
        "--derive {}",
        "--time-unit {}",
        "--time-unit s",
    ),
    "torques": (
        "--derive-method {}",
        "--derive-window {}",
        "--derive-order {}",
        "--derive {}",
        "--time-unit {}",
        "--time-unit s",
    ),
}
#: How a check of the time unit names the option and the way to say seconds.
TIME_UNIT_WORDS = DERIVE_WORDS["torques"][4:]

#: The parameters of ``rnea torques --derive`` that other log-reading commands share.
DERIVE_PARAMS = ("derive", "derive_method", "derive_window", "derive_order")
#: The words ``--derive`` takes (bare: ``auto``, measured qd used when the table has them).
DERIVE_VALUES = ("qdd", "all")


class OptionalValueOption(click.Option):
    """An option that may be given bare (``--derive``) or with one of ``values``
    (``--derive all``). A following word that is not one of them is left to the command
    (``rnea torques ur5 --derive log.csv``: log.csv stays the TRAJ argument)."""

    def __init__(self, *args, values=(), **kwargs):
        super().__init__(*args, **kwargs)
        self.values = tuple(values)

    def add_to_parser(self, parser, ctx):
        super().add_to_parser(parser, ctx)
        from click import parser as click_parser

        bare = getattr(
            click_parser, "FLAG_NEEDS_VALUE", getattr(click_parser, "_flag_needs_value", None)
        )
        match = getattr(parser, "_match_long_opt", None)
        if bare is None or match is None:
            return  # another click: the option takes the next word, as click does
        explicit = []

        def match_long(opt, explicit_value, state, _match=match):
            # --derive=WORD is meant as the value, whatever it is (an error if not ours).
            explicit.append(opt in self.opts and explicit_value is not None)
            try:
                _match(opt, explicit_value, state)
            finally:
                explicit.pop()

        parser._match_long_opt = match_long
        for opt in self.opts:
            option = getattr(parser, "_long_opt", {}).get(opt)
            if option is None:
                continue

            def process(value, state, _process=option.process):
                if (
                    isinstance(value, str)
                    and value.lower() not in self.values
                    and not (explicit and explicit[-1])
                ):
                    state.rargs.insert(0, value)  # not ours: the next argument
                    value = bare
                _process(value, state)

            option.process = process


def _derive_value(ctx, param, value):
    if value is None or value is False:
        return None
    v = str(value).strip().lower()
    if v in ("auto", "true"):
        return "auto"
    if v == "false":  # a job file's derive: false
        return None
    if v not in DERIVE_VALUES:
        raise click.BadParameter(
            f"expected {' or '.join(DERIVE_VALUES)} (or nothing), got {value!r}", ctx, param
        )
    return v


class _OptionalField(_Field, OptionalValueOption):
    """An option of the options object that may be given bare (``--derive``)."""


DERIVE_OPTIONS = (
    click.option(
        "--derive",
        cls=_OptionalField,
        part="derive",
        values=DERIVE_VALUES,
        is_flag=False,
        flag_value="auto",
        default=None,
        callback=_derive_value,
        metavar="[qdd|all]",
        help="Take qdd (and qd) from the time column and q (as `rnea derive` does) "
        "instead of reading them. Bare or qdd: measured qd columns, when the "
        "table has them all, are used as they are and qdd is derived from them "
        "(qdd: they must be there); all: qd and qdd both from q.",
    ),
    _field("derive")(
        "--derive-method",
        type=click.Choice(["local", "savgol", "spline", "central"]),
        default="local",
        show_default=True,
        help="With --derive: local (polynomial fits on the actual stamps, any "
        "stamps, a window chosen from the noise), savgol, spline or central; "
        "see `rnea derive`.",
    ),
    _field("derive")(
        "--derive-window",
        default=None,
        metavar="N|Ts|auto",
        help="With --derive: window in samples or seconds (0.02s); default auto "
        "(local: chosen from the noise); see `rnea derive`.",
    ),
    _field("derive")(
        "--derive-order",
        type=click.IntRange(min=2),
        default=3,
        show_default=True,
        help="With --derive: polynomial order of the local or savgol fit.",
    ),
)


#: How a contact of ``rnea torques`` / ``rnea explain`` (``--contact``) is modelled.
CONTACT_MODEL_OPTIONS = (
    click.option(
        "--point",
        multiple=True,
        metavar="NAME[,NAME...]",
        help="Make these contacts points: a force only, unilateral, inside the friction cone "
        "--mu about the frame's z axis.",
    ),
    click.option(
        "--mu",
        multiple=True,
        metavar="MU|NAME=MU",
        help="The friction coefficient of the point and surface contacts (default 0.7), or "
        "of one (NAME=MU). Repeatable.",
    ),
    click.option(
        "--sole",
        multiple=True,
        metavar="NAME=x0,x1,y0,y1",
        help="Make contact NAME a surface: a rectangle in its frame's x, y axes around the "
        "contact point (m); its centre of pressure stays inside, its yaw moment within "
        "friction. Repeatable.",
    ),
)


def contact_model_options(f):
    """--point, --mu and --sole: how each ``--contact`` is modelled (see
    :func:`rnea.jobs.contacts.setup`)."""
    for option in reversed(CONTACT_MODEL_OPTIONS):
        f = option(f)
    return f


def derive_options(f):
    """--derive [qdd|all], --derive-method, --derive-window and --derive-order (those of
    ``rnea torques``), for a command that reads logs; :func:`derivation` makes them the
    options object's ``derive`` (a :class:`rnea.jobs.differentiate.Derivation`)."""
    for option in reversed(DERIVE_OPTIONS):
        f = option(f)
    return f


def derivation(values: dict, options):
    """The :class:`rnea.jobs.differentiate.Derivation` of the :func:`derive_options` in
    ``values`` (the command's keyword arguments), or None without --derive (then the other
    derive options must be at their defaults). Its messages name these flags; an explicit
    --time-unit (even s) in the command's ``options`` turns off the check for stamps that
    look like ms."""
    if values.get("derive"):
        from rnea.jobs.differentiate import Derivation

        given = options.time_unit_given
        return Derivation(
            values["derive_method"],
            values["derive_window"],
            values["derive_order"],
            what=values["derive"],
            names=DERIVE_WORDS["torques"],
            check_unit=not given,
        )
    if (
        values.get("derive_method", "local"),
        values.get("derive_window"),
        values.get("derive_order", 3),
    ) != ("local", None, 3):
        fail("--derive-method, --derive-window and --derive-order need --derive")
    return None


def echo_said(source, said):
    """Print a command's warnings (``rnea: warning: SOURCE: ...``) and notes (what rnea
    chose: ``rnea: note: SOURCE: ...``)."""
    if not said:  # a plain run: no need of the derivation module's Note
        return
    from rnea.jobs.differentiate import Note

    for w in said:
        text = in_flags(w)
        click.echo(
            f"rnea: {'note' if isinstance(w, Note) else 'warning'}: {visible(f'{source}: {text}')}",
            err=True,
        )


def echo_pairs(pairs):
    """Print a job's (source, warning or note) pairs, as :func:`echo_said` does."""
    for source, w in pairs:
        echo_said(source, [w])


def _looks_like_friction(value) -> bool:
    """True when ``value``, the token after --friction, is a list of friction terms (or
    a near miss of one, to be reported) rather than the next argument (a robot, a file)."""
    import difflib

    from rnea.kernel.regressor import FRICTION_TERMS

    if not isinstance(value, str):
        return True  # click's marker for a bare --friction
    first = value.replace(";", ",").replace("@", ",").split(",")[0].strip()
    return (
        value.strip().lower() in ("", "true", "false")
        or first in FRICTION_TERMS
        or bool(difflib.get_close_matches(first, FRICTION_TERMS, n=1, cutoff=0.75))
    )


class _OptionalValue(click.Option):
    """An option whose value may be left out (then ``flag_value``): the next token is its
    value only when ``takes(token)``; otherwise it stays an argument of the command, so that
    ``--friction ROBOT TRAJ`` still reads ROBOT as the robot."""

    def __init__(self, *args, takes, **kwargs):
        super().__init__(*args, **kwargs)
        self._takes = takes

    def add_to_parser(self, parser, ctx):
        super().add_to_parser(parser, ctx)
        for name in self.opts:
            opt = parser._long_opt.get(name) or parser._short_opt.get(name)
            if opt is None:
                continue
            process = opt.process

            def checked(value, state, process=process):
                if not self._takes(value):
                    state.rargs.insert(0, value)
                    value = self.flag_value
                process(value, state)

            opt.process = checked


def _friction_value(ctx, param, value):
    # Not given (or false, as a job file writes it): no joint terms; bare --friction (or
    # true): today's set.
    if value is None or value.strip().lower() == "false":
        return False
    return True if value.strip().lower() in ("", "true") else value


def friction_option(help_text: str):
    """``--friction [TERMS]``: bare, armature, viscous and coulomb per joint (``True``);
    with TERMS, the joint terms of :func:`rnea.kernel.regressor.parse_friction` (``viscous,
    coulomb,offset``; ``...@JOINT,JOINT``; groups separated by ``;``). The command gets
    False, True or the text, as :func:`rnea.regressor`'s ``friction`` takes it."""
    return click.option(
        "--friction",
        cls=_OptionalValue,
        takes=_looks_like_friction,
        is_flag=False,
        flag_value="",
        default=None,
        metavar="[TERMS]",
        callback=_friction_value,
        help=help_text,
    )


#: The terms, for the help texts of the commands that take --friction.
FRICTION_HELP = (
    "TERMS: any of armature, viscous, coulomb (one magnitude both ways), "
    "coulomb_pos, coulomb_neg (qd > 0, qd < 0), offset, comma-separated "
    "(bare --friction: armature,viscous,coulomb); per joint as "
    "TERMS@JOINT,JOINT, groups separated by ';'."
)

effort_scale_option = click.option(
    "--effort-scale",
    default=None,
    metavar="SCALES",
    help="Measured efforts to joint torques: tau = effort * scale per joint. SCALES: n "
    "comma-separated numbers, or NAME=VALUE pairs (the other joints keep the robot's), "
    "or 'robot' (the robot's transmission: ratio * torque_constant).",
)


topic_option = click.option(
    "--topic",
    default="/joint_states",
    show_default=True,
    metavar="TOPIC",
    help="A ROS bag as LOG: the sensor_msgs/JointState topic read (effort as tau_meas).",
)


def log_inputs(paths, model, topic: str = "/joint_states") -> list:
    """The LOG arguments as the jobs read them: a ROS bag as a
    :class:`rnea.io.bags.BagInput` of ``model``'s joints on ``topic``, a table as its path;
    none: stdin."""
    from rnea.io.reader import is_bag

    out = []
    for path in paths or ("-",):
        if is_bag(path):
            from rnea.io.bags import BagInput

            path = BagInput(path, model.joint_names, topic)
        out.append(path)
    return out


def log_options(f):
    """The options of a command that reads measured logs as ``torques`` reads trajectories:
    --ftip, --columns, --degrees, --time-unit, --start, --end, --every, --threads,
    --ignore-extra, --debug."""
    for option in reversed(
        (
            ftip_option,
            columns_option,
            *UNITS_OPTIONS[:5],
            threads_option,
            ignore_extra_option,
            debug_option,
        )
    ):
        f = option(f)
    return f


tau_option = click.option(
    "--tau",
    "tau",
    default="tau_meas",
    show_default=True,
    metavar="PREFIX",
    help="The measured torques are the columns PREFIX1..PREFIXn.",
)


def measured_log_options(f):
    """The options of a command that reads logs of measured torques (``identify``,
    ``validate``): --tau, --topic, --effort-scale, the --derive options and
    :func:`log_options`."""
    for option in reversed(
        (tau_option, topic_option, effort_scale_option, derive_options, log_options)
    ):
        f = option(f)
    return f
