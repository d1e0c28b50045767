"""Griffe extension for the API reference: reST cross-reference roles in docstrings as links.

geoflap's docstrings are plain text with reST-style roles (``:func:`geoflap.x.y```,
``:mod:`.scp```, ``:class:`~Stroke```). mkdocstrings renders docstrings as Markdown, where a
role would show literally. This extension rewrites each role, once the package is loaded:
to a Markdown cross-reference (``[`title`][path]``, resolved by mkdocs-autorefs) when the
target is a public object that the reference renders, to a plain code span otherwise
(private names, other packages). ``~`` shows the last component only, as in Sphinx.

It also keeps a module's re-exported names (imported, then listed in its ``__all__``) out of
that module's section, so every object is documented once, where it is defined.
"""

from __future__ import annotations

import re
from typing import Any

import griffe

_ROLE = re.compile(r":(?:py:)?(?:func|meth|class|mod|attr|data|exc|obj|const):`([^`]+)`")


def _public(path: str) -> bool:
    return not any(part.startswith("_") for part in path.split("."))


class RolesToLinks(griffe.Extension):
    """Rewrite ``:role:`target``` in every docstring of the loaded package."""

    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader,
                   **kwargs: Any) -> None:
        self._collection = loader.modules_collection
        self._walk(pkg)

    def _walk(self, obj: griffe.Object) -> None:
        if obj.is_module and not obj.is_init_module and obj.exports:
            # a module that re-exports names defined elsewhere (``__all__``) would render
            # them a second time, and a reference to them would have two targets
            obj.exports = [name for name in obj.exports
                           if name not in obj.members or not obj.members[name].is_alias]
        if obj.docstring is not None:
            obj.docstring.value = _ROLE.sub(lambda m: self._replace(m.group(1), obj),
                                            obj.docstring.value)
        for member in obj.members.values():
            if not member.is_alias:
                self._walk(member)

    def _resolve(self, name: str, obj: griffe.Object) -> griffe.Object | None:
        candidates = []
        if name.startswith("."):
            package = obj.package if obj.is_module and obj.is_init_module else obj.module.parent
            base = package.path if package is not None else obj.module.path
            candidates.append(base + name)
        else:
            candidates.append(name)
            scope: griffe.Object | None = obj
            while scope is not None:
                candidates.append(f"{scope.path}.{name}")
                scope = scope.parent
        for path in candidates:
            try:
                found = self._collection.get_member(path)
            except (KeyError, ValueError, griffe.AliasResolutionError):
                continue
            try:
                return found.final_target if found.is_alias else found
            except griffe.AliasResolutionError:
                return None
        return None

    def _replace(self, target: str, obj: griffe.Object) -> str:
        short = target.startswith("~")
        name = target.lstrip("~")
        title = name.rsplit(".", 1)[-1] if short else name.lstrip(".")
        found = self._resolve(name, obj)
        if found is not None and _public(found.path) and found.path.startswith("geoflap."):
            return f"[`{title}`][{found.path}]"
        return f"`{title}`"
