"""The ``fwland`` command: a thin shell over the library (DESIGN rule 8).

Each subcommand lives in its own module ``fwland/cli/<name>.py`` exposing ``command`` (a
click command). Modules are imported lazily so ``fwland --help`` stays fast and an optional
extra missing for one command does not break the others. Library errors
(:class:`fwland.core.errors.FwlandError`) become one line on stderr and exit code 2. It may
import fwland.core, fwland.detector, fwland.sensing, fwland.metrics, fwland.io, fwland.sim,
fwland.logs and fwland.study (it is the top; subcommands import the library lazily).
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import click

from fwland import __version__
from fwland.core.errors import FwlandError

#: subcommand name -> (module, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "params": ("fwland.cli.params_cmd", "List PX4 LNDFW_* parameters or write a .params file."),
    "detect": ("fwland.cli.detect_cmd", "Run the PX4 land detector on a detector-cycle CSV."),
    "airframes": ("fwland.cli.fly_cmd", "List the bundled airframes and their scenarios."),
    "fly": ("fwland.cli.fly_cmd", "Fly one JSBSim scenario and write its trace and plot."),
    "sweep": ("fwland.cli.sweep_cmd", "Sweep LNDFW_* parameters over Monte Carlo flights."),
    "replay": ("fwland.cli.replay_cmd", "Replay a PX4 ULog through the land detector."),
    "logs": ("fwland.cli.logs_cmd", "Replay many PX4 logs at once: per-log table and aggregate."),
}


class LazyGroup(click.Group):
    """A click group whose subcommands are imported on first use."""

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(SUBCOMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        if cmd_name not in SUBCOMMANDS:
            return None
        module_name, _help = SUBCOMMANDS[cmd_name]
        module = importlib.import_module(module_name)
        cmd = getattr(module, f"{cmd_name}_command", None) or getattr(module, "command", None)
        if not isinstance(cmd, click.Command):
            raise RuntimeError(f"{module_name} does not define the '{cmd_name}' command")
        return cmd

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, help_) for name, (_m, help_) in SUBCOMMANDS.items()]
        with formatter.section("Commands"):
            formatter.write_dl(rows)

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except FwlandError as exc:
            click.echo(f"fwland: error: {exc}", err=True)
            ctx.exit(2)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="fwland")
def cli() -> None:
    """fwland: tune PX4's fixed-wing land detector (LNDFW_*) before you fly.

    \b
    Examples:
      fwland params                       # the LNDFW_* table for px4-1.18
      fwland detect cycles.csv -o out.csv # PX4's detector on your time series
      fwland fly --airframe zagi --scenario hand_launch -o run/
      fwland sweep                        # the default study on all airframes
    """


def main() -> None:
    """Console entry point."""
    try:
        cli.main(prog_name="fwland")
    except FwlandError as exc:  # errors raised outside invoke (e.g. in callbacks)
        click.echo(f"fwland: error: {exc}", err=True)
        sys.exit(2)
