"""The ``auvmodel`` command group.

Commands are imported only when they run (or show their own help), so ``auvmodel --help``
loads click alone — no numpy, scipy or pandas.  Exit codes: ``common.EXIT_CODES``.
"""
from __future__ import annotations

import importlib
import os
import sys

import click

# name → (module, function, one-line help); the help is here so that listing needs no import
COMMANDS = {
    "fit-damping": ("auvmodel.cli.fit_damping", "fit_damping",
                    "Fit quadratic damping to CFD or experiment sweeps; merge into a spec."),
    "merge": ("auvmodel.cli.merge", "merge",
              "Re-merge the damping sources of a spec into nominal models."),
    "added-mass": ("auvmodel.cli.added_mass", "added_mass",
                   "Added mass from WAMIT, MCC or a hull mesh (BEM), checked and merged."),
    "compensate": ("auvmodel.cli.compensate", "compensate",
                   "Nonlinear damping compensator and the linear plant's uncertainty margin."),
    "rigid-body": ("auvmodel.cli.rigid_body", "rigid_body",
                   "Rigid-body mass, inertia and buoyancy into the spec (M_RB, W, B)."),
    "linearize": ("auvmodel.cli.linearize", "linearize",
                  "Linear 6-DOF state space with its uncertainty box; YAML/JSON and MATLAB."),
    "uncertainty": ("auvmodel.cli.uncertainty", "uncertainty",
                    "Sample a spec's intervals: envelopes, Bode bands, margins, sensitivity."),
    "simulate": ("auvmodel.cli.simulate", "simulate",
                 "Simulate the nonlinear 6-DOF model (and its linear and compensated forms)."),
    "experiment": ("auvmodel.cli.experiment", "experiment",
                   "Experiment sources: pool runs, free-decay tests, free-running logs."),
    "cfd": ("auvmodel.cli.cfd", "cfd",
            "CFD study tools: mesh independence, validation, forced oscillation, sweeps."),
    "build": ("auvmodel.cli.build", "build",
              "Build a vehicle's spec, plots, exports and report from its manifest."),
    "batch": ("auvmodel.cli.batch", "batch",
              "Build many manifests in parallel; grouped failures, JSON and JUnit."),
    "diff": ("auvmodel.cli.batch", "diff",
             "Compare two specs number by number (exit 4 on drift)."),
    "export": ("auvmodel.cli.export", "export",
               "Export a spec for gz-sim, UUV Simulator, MSS (MAT) or as JSON."),
    "import": ("auvmodel.cli.import_model", "import_model",
               "Import a gz-sim, UUV Simulator, MSS or auvmodel model file into a spec."),
    "history": ("auvmodel.cli.history", "history",
                "Converged value of one run's monitor history."),
    "formats": ("auvmodel.cli.formats", "formats", "List the input formats auvmodel reads."),
    "validate": ("auvmodel.cli.validate", "validate",
                 "Fit % of a spec's predictions against free-running logs (exit 3: gate)."),
    "thrusters": ("auvmodel.cli.thrusters", "thrusters",
                  "Thrusters: configuration matrix, attainable wrench, speed envelope."),
}


def help_width() -> int:
    """The width click's help formatter would choose (the terminal's columns, at most 80,
    less 2, at least 50), found without ``shutil``: click imports it for
    ``shutil.get_terminal_size`` and with it zlib, bz2 and lzma, a tenth of ``--help``'s
    time."""
    try:
        columns = int(os.environ.get("COLUMNS", "0")) or os.get_terminal_size(
            sys.__stdout__.fileno()).columns
    except (AttributeError, ValueError, OSError):      # no terminal, a closed stdout
        columns = 80
    return max(min(columns, 80) - 2, 50)


class LazyGroup(click.Group):
    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        if name not in COMMANDS:
            return None
        module, attr, _ = COMMANDS[name]
        from .common import guard_outputs            # the output rule, checked before it runs
        return guard_outputs(getattr(importlib.import_module(module), attr))

    def invoke(self, ctx):
        from .common import error_boundary          # the one error boundary of every command
        args = [*getattr(ctx, "_protected_args", ()), *ctx.args]
        with error_boundary(next((a for a in args if not a.startswith("-")), None)):
            return super().invoke(ctx)

    def format_commands(self, ctx, formatter):
        rows = [(name, help_) for name, (_, _, help_) in COMMANDS.items()]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"],
                                              "terminal_width": help_width()})
@click.version_option(package_name="auvmodel", prog_name="auvmodel")
def cli():
    """Control-oriented models of underwater vehicles from CFD, panel-code and pool data.

    Units are SI; the frame is Fossen's body frame (x forward, y starboard, z down);
    damping is stored as positive D entries, tau = -(D_L + D_Q|nu|) nu.
    """


def main(argv=None) -> None:
    try:
        cli.main(args=argv, prog_name="auvmodel", standalone_mode=True)
    except SystemExit:
        raise
    sys.exit(0)


if __name__ == "__main__":
    main()
