"""``geoflap sweep``: morphology sweeps (:mod:`geoflap.sweep`).

``geoflap sweep run SPEC.toml --out DIR`` computes every design's objectives (a rerun into
``DIR`` resumes); ``geoflap sweep report DIR`` draws the figures and writes ``report.md``.
"""

from __future__ import annotations

from pathlib import Path

import click

from geoflap.cli.common import fail


@click.group()
def sweep() -> None:
    """Morphology sweeps: which flapper is best (design space, Dask, tidy table, report)."""


@sweep.command("run")
@click.argument("spec_file", metavar="SPEC.toml", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), required=True,
              help="output folder (a rerun into it resumes)")
@click.option("--seed", type=int, default=None,
              help="seed of the sampled designs and of the multistart starts  [default: the "
                   "spec's, else 0]")
@click.option("--workers", type=int, default=None,
              help="local processes  [default: the number of CPUs; 1 runs in this process]")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="run on this Dask scheduler instead (pip install 'geoflap[dask]')")
@click.option("--progress/--no-progress", default=True, show_default=True,
              help="progress bar on stderr, with the best design so far")
def run(spec_file, out, seed, workers, scheduler, progress) -> None:
    """Run the sweep SPEC.toml into --out DIR: one unit file per finished design and
    objective, then DIR/results.csv and DIR/results.parquet."""
    from geoflap.sweep.execute import run_sweep
    from geoflap.sweep.spec import load_spec

    if not spec_file.is_file():
        fail(f"SPEC.toml: no such file {str(spec_file)!r}")
    if seed is not None and seed < 0:
        fail(f"--seed must be an integer >= 0, got {seed}")
    if workers is not None and workers < 1:
        fail(f"--workers must be an integer >= 1 (local processes), got {workers}")
    if scheduler is not None and workers is not None:
        fail("--workers sets the local process pool; with --scheduler the Dask cluster's "
             "workers run the sweep: drop one of them")
    try:
        spec = load_spec(spec_file)
        if seed is not None:
            spec = spec.with_seed(seed)
    except ValueError as exc:
        fail(f"{spec_file}: {exc}")
    try:
        result = run_sweep(spec, out, workers=workers, scheduler=scheduler, progress=progress)
    except (ValueError, ImportError, ConnectionError, OSError) as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(f"{result.units} units ({len(spec.designs)} designs x {len(spec.rows)} "
               f"objective rows): {result.computed} computed, {result.loaded} loaded, "
               f"{result.failed} failed, {len(result.lost)} lost; {result.seconds:.1f} s")
    click.echo(f"wrote {out / 'results.csv'}" + (f" and {out / 'results.parquet'}"
                                                 if (out / "results.parquet").exists() else ""))
    for line in result.lost[:10]:
        click.echo(f"  lost (rerun to retry): {line}", err=True)
    if result.lost:
        raise click.ClickException(f"{len(result.lost)} units were lost by the executor; "
                                   f"rerun the same command to compute them")
    if result.failed:
        failed = [r for r in result.rows if r["status"] == "failed"]
        for r in failed[:5]:
            click.echo(f"  failed: design {r['design']} {r['objective']}: {r['error']}",
                       err=True)
        raise click.ClickException(f"{result.failed} units failed (rows with status 'failed' "
                                   f"in {out / 'results.csv'}; delete their files in "
                                   f"{out / 'units'} to retry)")


@sweep.command("report")
@click.argument("folder", metavar="DIR", type=click.Path(path_type=Path))
def report(folder) -> None:
    """Figures (value against each parameter, Pareto front, the best designs' strokes) and
    DIR/report.md naming the best flapper found and how it compares with Ross's."""
    from geoflap.sweep.report import write_report

    if not (folder / "results.csv").is_file() or not (folder / "spec.json").is_file():
        fail(f"DIR: {str(folder)!r} holds no sweep (results.csv and spec.json); run "
             f"'geoflap sweep run SPEC.toml --out {folder}' first")
    try:
        path = write_report(folder)
    except ValueError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(path.read_text(encoding="utf-8"))
    click.echo(f"wrote {path} and the figures in {folder}")
