"""Command line: ``afpform run | check | schema | post | calibrate | compare | diff | drape | sweep``.

Exit codes: 0 success, 2 bad input (DeckError: file:line:col, key path, what
was expected), 3 numerical failure (SolverError: step, time, where), 130
interrupted. No traceback for any of these.
"""

from __future__ import annotations

import json
import logging
import shlex
import sys

import click

from . import __version__
from .errors import DeckError, SolverError


def _fail(exc: Exception, code: int):
    click.echo(f"afpform: {exc}", err=True)
    sys.exit(code)


@click.group()
@click.version_option(__version__, prog_name="afpform")
@click.option("-v", "--verbose", is_flag=True, help="More log output.")
def main(verbose: bool):
    """afpform: explicit finite-element forming of AFP laminates."""
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")


def _load(deck_path, overrides):
    from .deck import load_deck
    return load_deck(deck_path, overrides)


@main.command()
@click.argument("deck_path", metavar="DECK", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE",
              help="Override a deck value, e.g. --set control.end_time=5 (repeatable).")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Output folder (default: output.dir of the deck).")
@click.option("--threads", type=int, default=None, help="Number of threads (default: all cores).")
@click.option("--progress/--no-progress", default=None, help="Progress display.")
@click.option("--resume", is_flag=True,
              help="Go on from the restart file of the output folder (the same deck; "
                   "control.end_time may be raised).")
@click.option("--resume-from", "resume_from", type=click.Path(dir_okay=False), default=None,
              metavar="FILE",
              help="Go on from this restart file instead (a kept one, output.restart.keep: "
                   "e.g. OUT/restart-t210.npz); the results after its time are written anew.")
def run(deck_path, overrides, out_dir, threads, progress, resume, resume_from):
    """Run the simulation described by DECK."""
    from .solver.interrupts import Terminated, terminate_on_sigterm
    from .solver.run import run_deck
    terminate_on_sigterm()
    try:
        deck = _load(deck_path, overrides)
        res = run_deck(deck, out_dir, threads, progress,
                       command_line=" ".join(shlex.quote(a) for a in sys.argv), resume=resume,
                       resume_from=resume_from)
    except DeckError as exc:
        _fail(exc, 2)
    except SolverError as exc:
        _fail(f"run stopped: {exc}\n  results so far are in the output folder; the restart "
              f"file (if any) holds the last output time before it", 3)
    except MemoryError as exc:
        _fail(f"run stopped: out of memory ({exc or 'no detail'}); results so far are in the "
              f"output folder", 3)
    except KeyboardInterrupt as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, Terminated) else "interrupted"
        click.echo(f"afpform: {what}; results so far are written and readable; the same "
                   f"command with --resume goes on from where it stopped", err=True)
        sys.exit(143 if isinstance(exc, Terminated) else 130)
    en = res.energies
    click.echo(f"completed: t = {res.time:.6g} in {res.steps} steps, {res.wall_s:.2f} s wall "
               f"({res.steps / max(res.wall_s, 1e-9):,.0f} steps/s)")
    if res.phase_s:
        # where the wall time went; 'other': start-up, the first call's compile, progress
        ph = dict(res.phase_s, other=max(res.wall_s - sum(res.phase_s.values()), 0.0))
        click.echo("time: " + ", ".join(f"{k.replace('_', ' ')} {v:.1f} s "
                                        f"({100 * v / max(res.wall_s, 1e-12):.0f} %)"
                                        for k, v in ph.items()))
    click.echo(f"energy: kinetic {en['kinetic']:.4g}, internal {en['internal']:.4g}, hourglass "
               f"{en['hourglass']:.4g}, damping {en['damping']:.4g}, "
               + (f"taken out by mass scaling {en['mass_scaling']:.4g}, " if en["mass_scaling"] else "")
               + f"external work {en['external']:.4g}; "
               f"balance error {100 * en['relative_error']:.3f} %")
    for w in res.warnings:
        click.echo(f"note: {w}")
    click.echo(f"results: {res.out_dir}/results.h5 and {res.out_dir}/*.pvd")


@main.command()
@click.argument("deck_path", metavar="DECK", type=click.Path(dir_okay=False))
@click.option("--set", "overrides", multiple=True, metavar="KEY.PATH=VALUE")
def check(deck_path, overrides):
    """Validate DECK and print a model summary without running."""
    from .solver.setup import build_model
    try:
        deck = _load(deck_path, overrides)
        model = build_model(deck)
    except DeckError as exc:
        _fail(exc, 2)
    click.echo(f"{deck.path}: valid deck (afpform {__version__})")
    if deck.data.get("title"):
        click.echo(f"title: {deck.data['title']}")
    click.echo(f"units: {deck.units}")
    click.echo(model.summary())
    from .model.memory import estimate_deck, format_gib, memory_limit
    est = estimate_deck(deck, counts={p: (int(sum(model.node_part == i)),
                                          int(sum(model.epart == i)))
                                      for i, p in enumerate(model.part_names)},
                        facets={t: int(sum(model.rig_ftool == k))
                                for k, t in enumerate(model.tool_names)})
    click.echo(f"memory estimate about {format_gib(est.total)} ({memory_limit(deck)[1]})")
    from .solver.integrator import Integrator
    for line in Integrator(model).initial_penetrations():
        click.echo(f"warning: {line}")
    click.echo(f"end time {deck.data['control']['end_time']:g}")


@main.command()
def schema():
    """Print the JSON Schema of a deck (for editors)."""
    from .deck import deck_json_schema
    click.echo(json.dumps(deck_json_schema(), indent=2))


@main.command()
@click.argument("results", type=click.Path())
@click.option("--out", "out_dir", type=click.Path(file_okay=False), default=None,
              help="Folder for the CSV and PNG (default: <results folder>/post).")
def post(results, out_dir):
    """Post-process a characterization test: the test's measured quantity (from the deck's
    'test' section) as CSV and PNG against the experiment, and its scalar results."""
    from pathlib import Path

    from .post.characterization import measure, results_file, write_outputs
    try:
        curve = measure(results)
    except DeckError as exc:
        _fail(exc, 2)
    out = Path(out_dir) if out_dir else results_file(results).parent / "post"
    csv_path, png = write_outputs(curve, out)
    click.echo(f"{curve.test} test: {curve.y_name} versus {curve.x_name}, {len(curve.x)} points")
    for k, v in curve.scalars.items():
        click.echo(f"  {k} = {v:.6g}")
    click.echo(f"wrote {csv_path} and {png}")


def _register_tools():
    """Post-processing and batch commands (their own modules, each a click command)."""
    from .batch.sweep import sweep
    from .drape.command import drape
    from .post.calibrate import calibrate_command
    from .post.compare import compare
    from .post.cross_section import section
    from .post.history_diff import diff
    for cmd in (calibrate_command, compare, diff, drape, section, sweep):
        main.add_command(cmd)


_register_tools()


if __name__ == "__main__":  # pragma: no cover
    main()
