"""``geoflap coordinates``: optimal (minimum-perturbation) coordinates, net-motion estimates
and metric stretch (:mod:`geoflap.coordinates`)."""

from __future__ import annotations

from pathlib import Path

import click

from geoflap.cli.common import echo_json, fail, load_stroke, output_path, physical_options

#: Default region per model: GeometricSystemPlotter's box for chain3, the paper's diamond.
_DEFAULT_REGION = {"chain3": "box:-2.5,-2.5,2.5,2.5", "flapper4": "diamond"}
_REGION_HELP = ("region of shape space: box:lo1,lo2,hi1,hi2, diamond, diamond:R, thin or "
                "vertices:x1,y1;x2,y2;... (convex); default chain3 box:-2.5,-2.5,2.5,2.5, "
                "flapper4 diamond")


def _region(spec: str | None, model):
    import numpy as np

    from geoflap.admissible.region import parse_polygon
    from geoflap.coordinates.domain import Box, ConvexPolygon

    text = spec if spec is not None else _DEFAULT_REGION.get(model.name, "diamond")
    try:
        name, sep, rest = text.partition(":")
        if name.strip().lower() == "box" and sep:
            nums = [float(v) for v in rest.split(",")]
            if len(nums) != 4:
                raise ValueError(f"'box:' needs 4 numbers lo1,lo2,hi1,hi2, got {text!r}")
            return Box((nums[0], nums[1]), (nums[2], nums[3]))
        poly = parse_polygon(text)
        return ConvexPolygon(tuple(map(tuple, np.asarray(poly.vertices, dtype=float))))
    except ValueError as exc:
        fail(f"--region: {exc}")


def _optimal(model, params, base_frame, region, degree, metric, translation):
    from geoflap.coordinates.frame_change import optimal_frame

    if degree < 2:
        fail(f"--degree must be >= 2, got {degree}")
    try:
        return optimal_frame(model, region, params, base_frame, degree, metric, translation)
    except ValueError as exc:
        fail(str(exc))


def estimates_object(model, params, samples, frame="optimal", *, base_frame=None, region=None,
                     degree: int = 24, metric: str = "euclidean",
                     translation: str = "poisson") -> dict:
    """The net-motion estimates of one stroke as a JSON-ready object: ``estimates`` (``exact``,
    ``bvi``, ``cbvi``, ``second_order``, each with ``x, y, beta``) and their ``errors``, in
    ``frame``: ``'optimal'`` (the minimum-perturbation frame over ``region``), an SE(2) frame
    name of the model (``None``: its first), or a frame object. Fails naming the bad value."""
    from geoflap.coordinates.estimates import estimates
    from geoflap.coordinates.frame_change import ChangedFrame, ModelFrame

    try:
        if frame == "optimal":
            fr = _optimal(model, params, base_frame, _region(region, model), degree, metric,
                          translation)
        elif frame is None or isinstance(frame, str):
            fr = ModelFrame.of(model, frame, params)
        else:
            fr = frame
        res = estimates(fr, samples)
    except ValueError as exc:
        fail(str(exc))
    errs = {k: {"translation": float(v[0]), "rotation": float(v[1])}
            for k, v in res.errors().items()}
    obj = {"model": model.name, "frame": fr.name, "estimates": res.as_dict(), "errors": errs}
    if isinstance(fr, ChangedFrame):
        obj["base_frame"] = fr.base.name
        obj["frame_change_at_start"] = dict(zip(("x", "y", "beta"),
                                               map(float, fr.change.group(samples[0])),
                                               strict=True))
    return obj


def _frame_options(func):
    func = click.option("--translation", type=click.Choice(["poisson", "coupled"]),
                        default="poisson", show_default=True,
                        help="translation step: Hatton & Choset's Poisson problems, or the "
                             "exact minimisation including the rotation-translation term")(func)
    func = click.option("--metric", type=click.Choice(["euclidean", "reduced"]),
                        default="euclidean", show_default=True,
                        help="inner product on one-forms (reduced: the metric M)")(func)
    func = click.option("--degree", default=24, show_default=True,
                        help="polynomial degree of the frame change")(func)
    func = click.option("--region", default=None, help=_REGION_HELP)(func)
    func = click.option("--base-frame", default=None,
                        help="SE(2) body frame the optimal frame starts from (default: the "
                             "model's first SE(2) frame)")(func)
    return func


@click.group()
def coordinates() -> None:
    """Optimal coordinates, net-motion estimates (BVI, corrected BVI, second order) and
    metric stretch."""


@coordinates.command()
@physical_options
@_frame_options
@click.option("--out", type=click.Path(path_type=Path), default=Path("results/coordinates"),
              show_default=True, help="folder for optimal_frame.json and the maps")
@click.option("--no-figures", is_flag=True, help="only the frame file")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def optimal(model, params, base_frame, region, degree, metric, translation, out, no_figures,
            as_json) -> None:
    """Compute the minimum-perturbation body frame over a region; write it and its maps."""
    reg = _region(region, model)
    fr = _optimal(model, params, base_frame, reg, degree, metric, translation)
    output_path(out, "--out", folder=True, create=True)
    files = [str(fr.save(out / "optimal_frame.json"))]
    if not no_figures:
        from geoflap.coordinates import maps

        names = model.shape_names
        for name, fig in (
            ("constraint_curvature", maps.curvature_rows([fr.base, fr], reg, "total",
                                                         shape_names=names)),
            ("exterior_curvature", maps.curvature_rows([fr.base, fr], reg, "exterior",
                                                       shape_names=names)),
            ("connection_fields", maps.connection_fields([fr.base, fr], reg,
                                                         shape_names=names)),
            ("frame_change", maps.frame_change_map(fr, shape_names=names)),
        ):
            files += [str(p) for p in maps.save(fig, out / f"{model.name}_{name}.png")]
    info = dict(fr.info)
    info["model"] = model.name
    info["files"] = files
    if as_json:
        echo_json(info)
        return
    click.echo(f"optimal coordinates of {model.name} (frame {fr.base.name}) over "
               f"{info['region']}, degree {degree}: {info['seconds']:.2f} s")
    for row in ("x", "y", "beta"):
        b, a = info["norm_before"][row], info["norm_after"][row]
        click.echo(f"  ||A_{row}||: {b:.6g} -> {a:.6g}" + (f" ({b / a:.2f}x smaller)" if a > 0
                                                            else ""))
    click.echo("wrote " + ", ".join(files))


@coordinates.command(name="estimates")
@physical_options
@click.option("--ellipse", default=None, help="stroke 'c1,c2,r1,r2[,tilt]' (rad)")
@click.option("--stroke", type=click.Path(path_type=Path), default=None,
              help="stroke file (.csv or .json)")
@click.option("--samples", default=128, show_default=True, help="samples of an --ellipse")
@click.option("--frame", default="optimal", show_default=True,
              help="body frame: 'optimal' or one of the model's SE(2) frames")
@click.option("--frame-file", type=click.Path(path_type=Path, exists=True), default=None,
              help="optimal_frame.json from 'geoflap coordinates optimal' (instead of "
                   "computing it)")
@_frame_options
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def estimates_command(model, params, ellipse, stroke, samples, frame, frame_file, base_frame,
                      region, degree, metric, translation, as_json) -> None:
    """Exact net motion of a stroke beside its BVI, corrected BVI and second-order estimate."""
    st = load_stroke(ellipse, stroke, None, samples)
    fr = None
    if frame_file is not None:
        from geoflap.coordinates.frame_change import ChangedFrame

        try:
            fr = ChangedFrame.load(frame_file)
        except ValueError as exc:
            fail(str(exc))
        if fr.base.model.name != model.name:
            fail(f"--frame-file was computed for {fr.base.model.name!r}, not {model.name!r}")
    obj = estimates_object(model, params, st.samples, frame if fr is None else fr,
                           base_frame=base_frame, region=region, degree=degree, metric=metric,
                           translation=translation)
    errs = obj["errors"]
    if as_json:
        echo_json(obj)
        return
    click.echo(f"{model.name}, frame {obj['frame']}: net motion per stroke (x, y, beta)")
    for name, v in obj["estimates"].items():
        tail = "" if name == "exact" else (f"   error {errs[name]['translation']:.3e} (x, y), "
                                           f"{errs[name]['rotation']:.3e} (beta)")
        click.echo(f"  {name:>12}: {v['x']:+.6e} {v['y']:+.6e} {v['beta']:+.6e}{tail}")


@coordinates.command()
@physical_options
@click.option("--region", "box_spec", default=None,
              help="box:lo1,lo2,hi1,hi2 (default chain3 box:-2.5,-2.5,2.5,2.5, flapper4 the "
                   "diamond's bounding box)")
@click.option("--grid", default=41, show_default=True, help="mesh nodes per axis")
@click.option("--ellipse", "ellipses", multiple=True, help="strokes to draw 'c1,c2,r1,r2[,tilt]'")
@click.option("--frame", default=None, help="colour by -DA of this SE(2) frame, or 'optimal'")
@click.option("--row", type=click.Choice(["x", "y", "beta"]), default="x", show_default=True)
@click.option("--out", type=click.Path(path_type=Path),
              default=Path("results/coordinates/stretch.png"),
              show_default=True, help="PNG (a PDF beside it)")
@click.option("--json", "as_json", is_flag=True, help="print one JSON object")
def stretch(model, params, box_spec, grid, ellipses, frame, row, out, as_json) -> None:
    """Draw shape space stretched so that the reduced metric looks Euclidean."""
    from geoflap.cli.common import ellipse_spec
    from geoflap.coordinates import maps
    from geoflap.coordinates.domain import Box
    from geoflap.coordinates.frame_change import ModelFrame
    from geoflap.coordinates.stretch import metric_stretch
    from geoflap.stroke.stroke import Stroke

    spec = box_spec if box_spec is not None else (
        "box:-2.5,-2.5,2.5,2.5" if model.name == "chain3" else "box:-3.1416,-3.1416,3.1416,"
        "3.1416")
    box = _region(spec, model)
    if not isinstance(box, Box):
        fail(f"--region must be a box 'box:lo1,lo2,hi1,hi2' for the stretch, got {spec!r}")
    if grid < 5:
        fail(f"--grid must be >= 5, got {grid}")
    try:
        base = ModelFrame.of(model, None, params)
        colour = None
        if frame == "optimal":
            colour = _optimal(model, params, None, box, 24, "euclidean", "poisson")
        elif frame is not None:
            colour = ModelFrame.of(model, frame, params)
        strokes = []
        for e in ellipses:
            c, r, tilt = ellipse_spec(e)
            strokes.append(Stroke.ellipse(c, r, tilt, n=128).samples)
        st = metric_stretch(base.metric, box, n=grid)
        fig = maps.stretch_map(st, colour, ("x", "y", "beta").index(row), strokes)
    except ValueError as exc:
        fail(str(exc))
    output_path(out, "--out", suffixes=(".png",), create=True)
    files = [str(p) for p in maps.save(fig, out)]
    obj = {"model": model.name, "region": box.describe(), "grid": grid, **st.distortion(),
           "files": files}
    if as_json:
        echo_json(obj)
        return
    click.echo(f"metric stretch of {model.name} over {box.describe()} ({grid}x{grid} mesh): "
               f"edge-length error RMS {obj['rms']:.3g}, max {obj['max']:.3g}")
    click.echo("wrote " + ", ".join(files))
