"""A user's swimmer as data: the model file (TOML) and the same structure as frozen dataclasses.

A :class:`ChainSpec` is a planar open chain of ``N`` ellipses (docs/physics.md, "General
chains"): per link ``a`` (semi-axis along the link), ``b`` (across it, ``0 < b < a``), ``c`` (joint
gap beyond the tip, joint at ``l = a + c`` from the centre) and the solid ``density``; one
``fluid_density``; shape variables ``s`` with joint angles ``q = P s + q0`` (``P`` the
``(N-1, n)`` matrix ``joints``, ``q0`` the ``offsets``; a free chain has ``P = I``); a body
frame ``link:K`` (centre and axis of link ``K``) or ``joint:K`` (the joint between links ``K``
and ``K+1``, axis along the mean of their angles), 1-based.

:func:`load_spec` reads a file, :func:`parse_spec` a dict (``tomllib.load``'s result); bad
input raises :class:`ValueError` naming the key, the value and what is allowed.
"""

from __future__ import annotations

import math
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from geoflap.model.params import ChainParams, LinkParams

_FRAME = re.compile(r"^(link|joint):([0-9]+)$")
#: Keys a model file may have, per table.
TOP_KEYS = ("name", "description", "fluid_density", "links", "shape", "frame")
LINK_KEYS = ("a", "b", "c", "density")
SHAPE_KEYS = ("variables", "joints", "offsets", "labels")
FRAME_KEYS = ("kind", "index", "forward", "rows")


@dataclass(frozen=True)
class Link:
    """One ellipse of the chain: semi-axes ``a > b > 0``, joint gap ``c >= 0``, density."""

    a: float
    b: float
    c: float = 0.0
    density: float = 1.0

    def __post_init__(self) -> None:
        for key in LINK_KEYS:
            _finite(getattr(self, key), key)
        if self.a <= 0:
            raise ValueError(f"a must be > 0 (semi-axis along the link), got {self.a!r}")
        if not 0 < self.b < self.a:
            raise ValueError(f"b must satisfy 0 < b < a = {self.a!r} (the long axis lies along "
                             f"the link), got b = {self.b!r}")
        if self.c < 0:
            raise ValueError(f"c must be >= 0 (joint gap beyond the tip), got {self.c!r}")
        if self.density < 0:
            raise ValueError(f"density must be >= 0 (solid density), got {self.density!r}")


@dataclass(frozen=True)
class ChainSpec:
    """A swimmer: links in chain order, the shape map ``q = P s + q0`` and the body frame.

    ``joints``: ``P`` as a tuple of ``N-1`` rows of ``n`` numbers (``None``: the free chain,
    ``P = I``); ``frame``: ``"link:K"`` or ``"joint:K"``; ``forward``: the connection row
    (``"x"`` or ``"y"``) whose net motion is the distance ``D`` a stroke travels.
    """

    name: str
    links: tuple[Link, ...]
    variables: tuple[str, ...] = ()
    joints: tuple[tuple[float, ...], ...] | None = None
    offsets: tuple[float, ...] | None = None
    frame: str = "link:1"
    forward: str = "x"
    fluid_density: float = 1.0
    description: str = ""
    labels: tuple[str, ...] = field(default=())
    #: the group rows kept in the frame: all of SE(2), or ("y",) / ("x",) for the exact 1-D
    #: reduction of a body symmetric about that axis at every shape (checked when built)
    rows: tuple[str, ...] = ("x", "y", "beta")

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not re.match(r"^[A-Za-z][A-Za-z0-9_.-]*$",
                                                          self.name):
            raise ValueError(f"name must start with a letter and hold only letters, digits, "
                             f"'_', '-', '.', got {self.name!r}")
        links = tuple(self.links)
        if len(links) < 2:
            raise ValueError(f"links: a chain needs at least 2 [[links]] tables, got "
                             f"{len(links)}")
        object.__setattr__(self, "links", links)
        _finite(self.fluid_density, "fluid_density")
        if self.fluid_density < 0:
            raise ValueError(f"fluid_density must be >= 0, got {self.fluid_density!r}")
        if self.fluid_density == 0 and all(link.density == 0 for link in links):
            raise ValueError("fluid_density and every link's density are 0: the body has no "
                             "inertia")
        nj = len(links) - 1
        if self.joints is None:
            n = nj
        else:
            rows = tuple(tuple(float(_finite(v, f"shape.joints[{i}][{j}]"))
                               for j, v in enumerate(_seq(row, f"shape.joints[{i}]")))
                         for i, row in enumerate(_seq(self.joints, "shape.joints")))
            if len(rows) != nj or not rows or len({len(r) for r in rows}) != 1 or not rows[0]:
                raise ValueError(f"shape.joints must be a matrix of {nj} rows (one per joint of "
                                 f"the {len(links)} links) with one column per shape variable, "
                                 f"got {[list(r) for r in rows]}")
            n = len(rows[0])
            object.__setattr__(self, "joints", rows)
        variables = tuple(self.variables) or tuple(f"s{i + 1}" for i in range(n))
        if len(variables) != n or len(set(variables)) != n or not all(
                isinstance(v, str) and v.isidentifier() for v in variables):
            raise ValueError(f"shape.variables must be {n} distinct identifiers (one per column "
                             f"of shape.joints, or per joint of a free chain), got "
                             f"{list(variables)}")
        object.__setattr__(self, "variables", variables)
        if self.offsets is not None:
            off = tuple(float(_finite(v, f"shape.offsets[{i}]"))
                        for i, v in enumerate(_seq(self.offsets, "shape.offsets")))
            if len(off) != nj:
                raise ValueError(f"shape.offsets must hold {nj} numbers (one per joint), got "
                                 f"{list(off)}")
            object.__setattr__(self, "offsets", off)
        labels = tuple(self.labels) or tuple(_label(v) for v in variables)
        if len(labels) != n:
            raise ValueError(f"shape.labels must hold {n} strings, got {list(labels)}")
        object.__setattr__(self, "labels", labels)
        kind, index = parse_frame(self.frame, len(links))
        object.__setattr__(self, "frame", f"{kind}:{index}")
        if self.forward not in ("x", "y"):
            raise ValueError(f"frame.forward must be 'x' or 'y' (the frame axis along which D "
                             f"is measured), got {self.forward!r}")
        rows = tuple(self.rows)
        if rows not in (("x", "y", "beta"), ("y",), ("x",)):
            raise ValueError(f"frame.rows must be ['x', 'y', 'beta'] (SE(2)), ['y'] or ['x'] "
                             f"(a translation along a symmetry axis), got {list(rows)}")
        if self.forward not in rows:
            raise ValueError(f"frame.forward {self.forward!r} must be one of frame.rows "
                             f"{list(rows)}")
        object.__setattr__(self, "rows", rows)

    @property
    def n_links(self) -> int:
        return len(self.links)

    @property
    def n_shape(self) -> int:
        return len(self.variables)

    def joint_matrix(self) -> tuple[tuple[float, ...], ...]:
        """``P`` ((N-1) x n): the identity for a free chain."""
        if self.joints is not None:
            return self.joints
        nj = self.n_links - 1
        return tuple(tuple(1.0 if i == j else 0.0 for j in range(nj)) for i in range(nj))

    def joint_offsets(self) -> tuple[float, ...]:
        return self.offsets if self.offsets is not None else (0.0,) * (self.n_links - 1)

    def params(self) -> ChainParams:
        """The links as :class:`ChainParams` (``b_over_a = b / a``)."""
        return ChainParams(tuple(
            LinkParams(a=float(k.a), b_over_a=float(k.b) / float(k.a), c=float(k.c),
                       rho_s=float(k.density), rho_f=float(self.fluid_density))
            for k in self.links))

    def as_dict(self) -> dict[str, Any]:
        """The model file's structure (for ``tomllib``-style round trips and hashing)."""
        shape: dict[str, Any] = {"variables": list(self.variables), "labels": list(self.labels)}
        if self.joints is not None:
            shape["joints"] = [list(r) for r in self.joints]
        if self.offsets is not None:
            shape["offsets"] = list(self.offsets)
        kind, index = self.frame.split(":")
        return {"name": self.name, "description": self.description,
                "fluid_density": self.fluid_density,
                "links": [{"a": k.a, "b": k.b, "c": k.c, "density": k.density}
                          for k in self.links],
                "shape": shape,
                "frame": {"kind": kind, "index": int(index), "forward": self.forward,
                          "rows": list(self.rows)}}


def _label(name: str) -> str:
    m = re.match(r"^([A-Za-z]+)([0-9]+)$", name)
    greek = {"alpha", "beta", "gamma", "theta", "phi", "psi", "eta", "delta"}
    if m:
        base = "\\" + m.group(1) if m.group(1) in greek else m.group(1)
        return f"${base}_{{{m.group(2)}}}$"
    return f"${name}$"


def _finite(value: Any, key: str) -> Any:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ValueError(f"{key} must be a finite number, got {value!r}")
    return value


def _seq(value: Any, key: str) -> tuple:
    if isinstance(value, str) or not isinstance(value, list | tuple):
        raise ValueError(f"{key} must be a list, got {value!r}")
    return tuple(value)


def parse_frame(text: str, n_links: int) -> tuple[str, int]:
    """``"link:K"`` / ``"joint:K"`` (1-based) -> ``(kind, K)``, checked against the chain."""
    m = _FRAME.match(str(text).strip())
    if not m:
        raise ValueError(f"frame must be 'link:K' (K = 1..{n_links}) or 'joint:K' "
                         f"(K = 1..{n_links - 1}), got {text!r}")
    kind, index = m.group(1), int(m.group(2))
    top = n_links if kind == "link" else n_links - 1
    if not 1 <= index <= top:
        raise ValueError(f"frame {text!r}: {kind} index must be in 1..{top} for a chain of "
                         f"{n_links} links, got {index}")
    return kind, index


def _unknown(table: dict, allowed: tuple[str, ...], where: str) -> None:
    extra = sorted(set(table) - set(allowed))
    if extra:
        raise ValueError(f"unknown key{'s' if len(extra) > 1 else ''} {', '.join(extra)} in "
                         f"{where}; allowed: {', '.join(allowed)}")


def parse_spec(data: dict[str, Any], default_name: str = "model") -> ChainSpec:
    """A :class:`ChainSpec` from the model file's tables (what ``tomllib.load`` returns)."""
    if not isinstance(data, dict):
        raise ValueError(f"a model file holds tables, got {type(data).__name__}")
    _unknown(data, TOP_KEYS, "the model file")
    links_data = data.get("links")
    if not isinstance(links_data, list) or not links_data:
        raise ValueError(f"links: the model file needs one [[links]] table per link (at least "
                         f"2), got {links_data!r}")
    links = []
    for i, table in enumerate(links_data):
        where = f"links[{i}] (link {i + 1})"
        if not isinstance(table, dict):
            raise ValueError(f"{where} must be a table with keys {', '.join(LINK_KEYS)}")
        _unknown(table, LINK_KEYS, where)
        for key in ("a", "b"):
            if key not in table:
                raise ValueError(f"{where}: missing key {key!r} (every link needs a and b)")
        try:
            links.append(Link(**table))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    shape = data.get("shape", {})
    if not isinstance(shape, dict):
        raise ValueError(f"shape must be a table with keys {', '.join(SHAPE_KEYS)}")
    _unknown(shape, SHAPE_KEYS, "[shape]")
    frame = data.get("frame", {"kind": "link", "index": 1})
    if not isinstance(frame, dict):
        raise ValueError(f"frame must be a table with keys {', '.join(FRAME_KEYS)}")
    _unknown(frame, FRAME_KEYS, "[frame]")
    kind = frame.get("kind", "link")
    if kind not in ("link", "joint"):
        raise ValueError(f"frame.kind must be 'link' or 'joint', got {kind!r}")
    index = frame.get("index", 1)
    if isinstance(index, bool) or not isinstance(index, int):
        raise ValueError(f"frame.index must be an integer (1-based), got {index!r}")
    variables = shape.get("variables", ())
    return ChainSpec(
        name=data.get("name", default_name),
        links=tuple(links),
        variables=tuple(_seq(variables, "shape.variables")) if variables else (),
        joints=shape.get("joints"),
        offsets=shape.get("offsets"),
        frame=f"{kind}:{index}",
        forward=frame.get("forward", "x"),
        fluid_density=data.get("fluid_density", 1.0),
        description=str(data.get("description", "")),
        labels=tuple(_seq(shape["labels"], "shape.labels")) if "labels" in shape else (),
        rows=tuple(_seq(frame["rows"], "frame.rows")) if "rows" in frame else ("x", "y", "beta"),
    )


def load_spec(path: str | os.PathLike[str]) -> ChainSpec:
    """Read a model file (TOML); errors name the file, the key and the value."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise ValueError(f"cannot read model file {str(path)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"model file {str(path)!r} is not valid TOML: {exc}") from None
    try:
        return parse_spec(data, default_name=re.sub(r"[^A-Za-z0-9_.-]", "_", path.stem) or "m")
    except ValueError as exc:
        raise ValueError(f"model file {str(path)!r}: {exc}") from None
