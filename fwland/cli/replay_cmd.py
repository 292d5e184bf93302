"""``fwland replay``: replay a PX4 ULog through the land detector PX4 ran on its vehicle (a
shell over :func:`fwland.logs.dispatch.replay_log`)."""

from __future__ import annotations

from pathlib import Path

import click

from fwland.core.grid import parse_assignments, parse_grid
from fwland.io.files import check_not_an_input
from fwland.logs.dispatch import VEHICLES, replay_log
from fwland.logs.mc_files import format_mc_report, write_mc_outputs
from fwland.logs.mc_replay import McReplayResult
from fwland.logs.replay import DEFAULT_TOLERANCE_S
from fwland.logs.replay_files import OUTPUT_NAMES, format_report, write_outputs
from fwland.study.checks import check_input_file, check_output_dir


@click.command(name="replay")
@click.argument("log", type=click.Path(path_type=Path))
@click.option(
    "-o",
    "--out",
    "out_dir",
    type=click.Path(path_type=Path),
    metavar="DIR",
    default=None,
    help="Output directory [default: ./<LOG stem>_replay].",
)
@click.option(
    "--profile",
    default="auto",
    show_default=True,
    help="Detector profile (px4-1.* fixed wing, px4-mc-* multicopter/VTOL), or 'auto' to pick "
    "it from the log's version and parameters.",
)
@click.option(
    "--vehicle",
    type=click.Choice(VEHICLES),
    default="auto",
    show_default=True,
    help="Which detector, when the log does not say which vehicle flew it (vehicle_status, "
    "MAV_TYPE, VT_TYPE, SYS_AUTOSTART).",
)
@click.option(
    "--set",
    "assignments",
    multiple=True,
    metavar="NAME=VALUE",
    help="Override a parameter taken from the log (repeatable).",
)
@click.option(
    "--grid",
    "grid_specs",
    multiple=True,
    metavar="NAME=START:STOP:STEP|V1,V2",
    help="What-if axis; writes grid.csv with one row per grid point (repeatable).",
)
@click.option(
    "--tolerance",
    "tolerance_s",
    type=float,
    default=DEFAULT_TOLERANCE_S,
    show_default=True,
    help="Max |replay - logged| in s for a transition to count as reproduced.",
)
@click.option(
    "--allow-truncated", is_flag=True, help="Replay the readable part of a truncated log."
)
@click.option("--no-plot", is_flag=True, help="Do not write replay.png.")
def replay_command(
    log: Path,
    out_dir: Path | None,
    profile: str,
    vehicle: str,
    assignments: tuple[str, ...],
    grid_specs: tuple[str, ...],
    tolerance_s: float,
    allow_truncated: bool,
    no_plot: bool,
) -> None:
    """Replay a PX4 flight log (.ulg) through the land detector PX4 ran on its vehicle.

    Fixed wings go through the fixed-wing detector (LNDFW_*), multicopters and VTOLs through
    the multicopter one (LNDMC_*; a VTOL's multicopter stages only while it hovers). Reads
    the detector's inputs from LOG, steps the detector at the firmware's rate holding each
    logged topic's last value, uses the log's own parameters (unless --set), and prints every
    reconstructed transition next to the logged one with its cause. Writes
    detector_inputs.csv (input of `fwland detect`), replay.params (the values used),
    replay.csv, replay.json, replay.png and, with --grid, grid.csv.

    \b
    Examples:
      fwland replay flight.ulg -o replay/
      fwland replay flight.ulg --set LNDFW_AIRSPD_MAX=6 --grid LNDFW_VEL_XY_MAX=3:6:0.5
      fwland replay quad.ulg --grid LNDMC_Z_VEL_MAX=0.1:0.5:0.05 --grid MPC_THR_HOVER=0.4,0.5
    """
    target = out_dir if out_dir is not None else Path(f"{log.stem}_replay")
    if log.exists():  # (a missing log is the reader's "no such log file")
        check_input_file(log, option="LOG", hint="give a .ulg file")
    check_output_dir(target)
    check_not_an_input([("-o", target / name) for name in OUTPUT_NAMES], {"LOG": log})
    # with --profile auto the ranges are checked once the log has chosen the profile
    known = None if profile == "auto" else profile
    result = replay_log(
        log,
        vehicle=vehicle,
        profile=profile,
        overrides=parse_assignments(assignments, known),
        grid=parse_grid(grid_specs, known),
        tolerance_s=tolerance_s,
        allow_truncated=allow_truncated,
    )
    if isinstance(result, McReplayResult):
        paths = write_mc_outputs(result, target, plot=not no_plot)
        click.echo(format_mc_report(result))
        vehicle_opt = " --vehicle multicopter"
    else:
        paths = write_outputs(result, target, plot=not no_plot)
        click.echo(format_report(result))
        vehicle_opt = ""
    click.echo("wrote:    " + ", ".join(str(p) for p in paths))
    click.echo(
        f"re-run:   fwland detect{vehicle_opt} {target / 'detector_inputs.csv'} --profile "
        f"{result.profile.name} --params {target / 'replay.params'} -o detect.csv"
    )
