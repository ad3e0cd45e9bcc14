"""``afpform drape``: kinematic draping from a YAML spec and/or command-line options.

The click command object is :data:`drape` (registered on the ``afpform``
group with ``main.add_command(drape)``). Spec keys (see docs/drape.md)::

    surface:                       # exactly one kind (tools.py generator names)
      hemisphere_punch: {radius: 100, origin: [0, 0, 0]}
    seed: [0, 0]                   # [x, y] vertical projection, or [x, y, z] closest point
    angles: [0, 90]                # fibre 1, fibre 2 (deg from reference, about the normal)
    reference: [1, 0, 0]           # optional; default global x projected on the tangent plane
    step: 5                        # link length L (> 0)
    cells: 20                      # or [ni, nj], [i-, i+, j-, j+]; or size: a length
    output:
      mesh: ply.vtu                # quad shell mesh (.vtu/.vtk/.msh carry cell data)
      shear_map: shear.vtu
      flat: flat.vtu
      outline: outline.csv

Exit codes: 0 done, 2 bad input (spec errors as file:line:col, key path and
what was expected; option errors name the option). No traceback.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from ..errors import DeckError
from .surfaces import DrapeError

__all__ = ["drape", "run_spec"]

SPEC_KEYS = ("surface", "seed", "angles", "reference", "step", "cells", "size", "output")
OUTPUT_KEYS = ("mesh", "shear_map", "flat", "outline")


class _Source:
    """Where each spec value came from: the YAML file (with marks) or a command-line option."""

    def __init__(self, file: str | None = None, text: str | None = None, marks=None):
        self.file = file
        self.text = text
        self.marks = marks
        self.options: dict[tuple, str] = {}     # keypath prefix -> option name

    def option_for(self, keypath: tuple) -> str | None:
        for n in range(len(keypath), 0, -1):
            opt = self.options.get(tuple(keypath[:n]))
            if opt:
                return opt
        return None

    def error(self, keypath: tuple, message: str, prefer: str = "value") -> Exception:
        opt = self.option_for(keypath)
        if opt is not None:
            return click.BadParameter(message, param_hint=f"'{opt}'")
        if self.marks is None:
            return click.UsageError(message)
        from ..deck.yaml_marks import make_excerpt
        mark, _ = self.marks.lookup(tuple(keypath), prefer)
        if mark is None:
            return DeckError(message, file=self.file, keypath=keypath)
        return DeckError(message, file=mark.file, line=mark.line, col=mark.col,
                         keypath=keypath, excerpt=make_excerpt(self.text, mark.line, mark.col))


def _did_you_mean(word: str, choices) -> str:
    import difflib
    m = difflib.get_close_matches(str(word), list(choices), n=1)
    return f" (did you mean '{m[0]}'?)" if m else ""


def _describe(value) -> str:
    from ..deck.yaml_marks import describe_value
    return describe_value(value)


def _load_spec(path: Path) -> tuple[dict, _Source]:
    from ..deck.yaml_marks import parse_yaml
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise click.BadParameter(f"spec file {str(path)!r} does not exist",
                                 param_hint="'SPEC'") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise click.BadParameter(f"cannot read spec file {str(path)!r}: {exc}",
                                 param_hint="'SPEC'") from None
    data, marks = parse_yaml(text, str(path))
    src = _Source(str(path), text, marks)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise src.error((), f"a drape spec is a mapping of {', '.join(SPEC_KEYS)}; found "
                            f"{_describe(data)}")
    return data, src


def _parse_option_value(text: str, option: str, src: _Source):
    """A YAML value from an option; 'a,b,c' without brackets is the list [a, b, c]."""
    from ..deck.yaml_marks import parse_scalar
    t = text.strip()
    if "," in t and not t.startswith(("[", "{")):
        t = f"[{t}]"
    try:
        return parse_scalar(t)
    except DeckError as exc:
        raise click.BadParameter(f"cannot read {text!r}: {exc.message}",
                                 param_hint=f"'{option}'") from None


def _apply_options(data: dict, src: _Source, opts: dict) -> None:
    if opts.get("surface") is not None:
        data["surface"] = {opts["surface"]: {}}
        src.options[("surface",)] = "--surface"
    for item in opts.get("params") or ():
        if "=" not in item:
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="'--param'")
        key, val = item.split("=", 1)
        key = key.strip()
        surf = data.get("surface")
        if not isinstance(surf, dict) or len(surf) != 1:
            raise click.BadParameter("--param needs a surface (--surface KIND or the spec's "
                                     "surface)", param_hint="'--param'")
        kind = next(iter(surf))
        if not isinstance(surf[kind], dict):
            surf[kind] = {}
        value = _parse_option_value(val, "--param", src)
        if kind == "file" and key == "path" and isinstance(value, str):
            value = str(Path.cwd() / value)        # option paths: from the working directory
        surf[kind][key] = value
        src.options[("surface", kind, key)] = "--param"
    for key, opt in (("seed", "--seed"), ("angles", "--angles"), ("reference", "--reference"),
                     ("cells", "--cells"), ("size", "--size")):
        if opts.get(key) is not None:
            data[key] = _parse_option_value(opts[key], opt, src)
            src.options[(key,)] = opt
            if key in ("cells", "size"):
                data.pop("size" if key == "cells" else "cells", None)
    if opts.get("step") is not None:
        data["step"] = opts["step"]
        src.options[("step",)] = "--step"
    for key, opt in (("mesh", "--output"), ("shear_map", "--shear-map"), ("flat", "--flat"),
                     ("outline", "--outline")):
        if opts.get(key) is not None:
            out = data.get("output")
            if not isinstance(out, dict):
                out = data["output"] = {}
            out[key] = opts[key]
            src.options[("output", key)] = opt


def _check_keys(data: dict, src: _Source) -> None:
    for k in data:
        if k not in SPEC_KEYS:
            raise src.error((k,), f"unknown key '{k}'{_did_you_mean(k, SPEC_KEYS)}; a drape "
                                  f"spec has {', '.join(SPEC_KEYS)}", prefer="key")
    if "surface" not in data:
        raise src.error((), "the spec needs 'surface' (e.g. surface: {hemisphere_punch: "
                            "{radius: 100}}), or give --surface")
    if "step" not in data:
        raise src.error((), "the spec needs 'step' (the link length L), or give --step")
    out = data.get("output")
    if out is not None:
        if not isinstance(out, dict):
            raise src.error(("output",), f"output must be a mapping of {', '.join(OUTPUT_KEYS)} "
                                         f"to file names; found {_describe(out)}")
        for k, v in out.items():
            if k not in OUTPUT_KEYS:
                raise src.error(("output", k), f"unknown output '{k}'"
                                               f"{_did_you_mean(k, OUTPUT_KEYS)}; expected "
                                               f"{', '.join(OUTPUT_KEYS)}", prefer="key")
            if not isinstance(v, str) or not v.strip():
                raise src.error(("output", k), f"output.{k} must be a file name; found "
                                               f"{_describe(v)}")


def _surface(data: dict, src: _Source, base_dir: Path):
    from .surfaces import surface_from_spec, surface_kinds
    surf = data["surface"]
    kinds = surface_kinds()
    if isinstance(surf, str):
        surf = {surf: {}}
    if not isinstance(surf, dict) or len(surf) != 1:
        raise src.error(("surface",), f"surface must be a mapping with exactly one kind, e.g. "
                                      f"{{hemisphere_punch: {{radius: 100}}}}; found "
                                      f"{_describe(surf)}. Kinds: {', '.join(kinds)}")
    kind, params = next(iter(surf.items()))
    if kind not in kinds:
        raise src.error(("surface", kind), f"unknown surface kind '{kind}'"
                                           f"{_did_you_mean(kind, kinds)}; expected one of "
                                           f"{', '.join(kinds)}", prefer="key")
    if params is None:
        params = {}
    if not isinstance(params, dict):
        raise src.error(("surface", kind), f"the parameters of surface {kind} must be a "
                                           f"mapping; found {_describe(params)}")
    try:
        return surface_from_spec(kind, params, base_dir)
    except DrapeError as exc:
        if exc.key is not None and exc.key in params:
            raise src.error(("surface", kind, exc.key), exc.message,
                            prefer="key" if exc.message.startswith("unknown") else "value") \
                from None
        raise src.error(("surface", kind), exc.message, prefer="key") from None


def run_spec(data: dict, src: _Source, base_dir: Path, out_base: Path):
    """Build the surface, drape, write the outputs. Returns (result, written [(what, path)])."""
    from .fishnet import drape, write_flat, write_mesh, write_outline_csv, write_shear_map
    _check_keys(data, src)
    surface = _surface(data, src, base_dir)
    try:
        result = drape(surface, data["step"], seed=data.get("seed"), angles=data.get("angles"),
                       reference=data.get("reference"), cells=data.get("cells"),
                       size=data.get("size"))
    except DrapeError as exc:
        key = exc.key if exc.key in data else None
        if key is None and exc.key in ("cells", "size"):
            key = "size" if "size" in data else "cells"
            if key not in data:
                key = None
        raise src.error((key,) if key else (), exc.message) from None
    written = []
    writers = {"mesh": write_mesh, "shear_map": write_shear_map, "flat": write_flat,
               "outline": write_outline_csv}
    for key in OUTPUT_KEYS:
        name = (data.get("output") or {}).get(key)
        if not name:
            continue
        p = Path(name)
        if not p.is_absolute():
            p = (Path.cwd() if src.option_for(("output", key)) else out_base) / p
        try:
            writers[key](result, p)
        except DrapeError as exc:
            raise src.error(("output", key), exc.message) from None
        written.append((key, p))
    return result, written


@click.command("drape")
@click.argument("spec", required=False, type=click.Path(dir_okay=False, path_type=Path))
@click.option("--surface", "surface", metavar="KIND",
              help="Surface kind (a tools.py generator name, plane, sphere, cylinder or file); "
                   "replaces the spec's surface.")
@click.option("-p", "--param", "params", multiple=True, metavar="KEY=VALUE",
              help="A surface parameter, e.g. -p radius=100 -p origin=[0,0,0] (repeatable).")
@click.option("--seed", metavar="X,Y[,Z]", help="Seed: x,y (vertical projection on the surface) "
                                                "or x,y,z (closest point).")
@click.option("--angles", metavar="A1[,A2]", help="Fibre directions in degrees from the "
                                                  "reference (default 0,90; one angle a: a,a+90).")
@click.option("--reference", metavar="X,Y,Z", help="Reference direction (default global x).")
@click.option("--step", type=float, metavar="L", help="Link length of the net (> 0).")
@click.option("--cells", metavar="N|NI,NJ|I-,I+,J-,J+", help="Net extent in cells.")
@click.option("--size", metavar="S|S1,S2", help="Net extent: longest generator half length.")
@click.option("-o", "--output", "mesh", metavar="FILE",
              help="Shell mesh of the net (.vtu, .vtk, .msh with cell data; any meshio format).")
@click.option("--shear-map", "shear_map", metavar="FILE.vtu", help="Shear-angle map (VTU).")
@click.option("--flat", metavar="FILE.vtu", help="Flat pattern with its outline (VTU).")
@click.option("--outline", metavar="FILE.csv", help="Flat-pattern outline (CSV loop,x,y).")
def drape(spec, **opts):
    """Drape a fabric net on a tool surface (fishnet / pin-jointed net kinematics).

    SPEC is a YAML file (surface, seed, angles, reference, step, cells|size,
    output); options override its keys. Prints the number of net nodes and
    the max and mean shear angle.
    """
    try:
        if spec is not None:
            data, src = _load_spec(spec)
            base = spec.parent
        else:
            data, src = {}, _Source()
            base = Path.cwd()
        _apply_options(data, src, opts)
        result, written = run_spec(data, src, base, base)
    except DeckError as exc:
        click.echo(f"afpform: {exc}", err=True)
        sys.exit(2)
    click.echo(f"surface: {result.surface.describe()}")
    p, n = result.seed, result.normal
    click.echo(f"seed: [{p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}], normal [{n[0]:.4g}, {n[1]:.4g}, "
               f"{n[2]:.4g}]; fibre 1 at {result.angles[0]:g} deg, fibre 2 at "
               f"{result.angles[1]:g} deg from the reference")
    click.echo(result.summary())
    if result.n_cells == 0:
        click.echo("warning: the net has no complete cell (is the step too long for the "
                   "surface?)")
    for what, path in written:
        click.echo(f"wrote {what.replace('_', ' ')}: {path}")
    if not written:
        click.echo("note: no output file written (give output: {mesh: FILE} or -o FILE)")
