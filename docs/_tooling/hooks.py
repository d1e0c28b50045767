"""MkDocs hooks of geoflap's site (``hooks:`` in ``mkdocs.yml``).

* The API reference is generated from the package tree at build time: one page per
  subpackage, i.e. pipeline stage (``api/<stage>.md``), holding the stage's package
  docstring and then every public module in it, rendered by mkdocstrings from the
  docstrings. A module added to a stage appears without editing the docs; a new stage gets a
  page too (to be added to the navigation), so every cross-reference has a target.
* Pages that other parts of the project deliver (:data:`RESERVED`, and the API pages of
  stages in :data:`STAGES` that are not in the package yet) have their places in the
  navigation. Until a page exists, its navigation entry is dropped and links to it are shown
  as plain text, so the strict build passes; once it exists, nothing is changed.
"""

from __future__ import annotations

import logging
import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.hooks.geoflap")

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "geoflap"

#: Stage subpackages in pipeline order, with their page titles.
STAGES = {
    "model": "Model",
    "geometry": "Geometry",
    "stroke": "Strokes",
    "dynamics": "Dynamics",
    "admissible": "Admissible shapes",
    "optimize": "Optimisation",
    "analysis": "Analysis",
    "relax": "Relaxation",
    "plot": "Plots",
    "jobs": "Jobs",
    "coordinates": "Coordinates",
    "sweep": "Sweeps",
    "explore": "Explorer",
    "cli": "Command line",
}

#: Pages written elsewhere in the project; their places are kept in the navigation.
RESERVED = (
    "optimizer.md", "models.md", "continuous-strokes.md", "cli.md", "explorer.md",
    "sweeps.md", "coordinates.md",
)

_missing: set[str] = set()


def _modules(directory: Path, dotted: str) -> list[str]:
    """Public modules below a package directory, depth first, in name order."""
    found = []
    for path in sorted(directory.iterdir()):
        if path.name.startswith("_"):
            continue
        if path.is_dir() and (path / "__init__.py").exists():
            found.append(f"{dotted}.{path.name}")
            found.extend(_modules(path, f"{dotted}.{path.name}"))
        elif path.suffix == ".py":
            found.append(f"{dotted}.{path.stem}")
    return found


def _stage_page(dotted: str, title: str, directory: Path, top_level: bool = False) -> str:
    lines = [f"# {title}: `{dotted}`", "", f"::: {dotted}", "    options:",
             "      members: false", "      show_root_heading: false", ""]
    modules = (
        [f"geoflap.{p.stem}" for p in sorted(directory.glob("*.py"))
         if not p.name.startswith("_")]
        if top_level else _modules(directory, dotted)
    )
    for module in modules:
        lines += [f"::: {module}", ""]
    return "\n".join(lines)


def _prune(nav: list) -> list:
    kept = []
    for item in nav:
        if isinstance(item, dict):
            (title, value), = item.items()
            if isinstance(value, list):
                value = _prune(value)
                if value:
                    kept.append({title: value})
            elif value not in _missing:
                kept.append(item)
        elif item not in _missing:
            kept.append(item)
    return kept


def on_config(config):
    docs = Path(config["docs_dir"])
    _missing.clear()
    _missing.update(page for page in RESERVED if not (docs / page).exists())
    _missing.update(f"api/{stage}.md" for stage in STAGES
                    if not (PACKAGE / stage / "__init__.py").exists())
    for page in sorted(_missing):
        log.info("reserved page %s is not there yet: left out of the navigation", page)
    if config["nav"]:
        config["nav"] = _prune(config["nav"])
    return config


def on_files(files: Files, config) -> Files:
    pages = {"api/geoflap.md": _stage_page("geoflap", "Package", PACKAGE, top_level=True)}
    found = {p.name for p in PACKAGE.iterdir()
             if (p / "__init__.py").exists() and not p.name.startswith("_")}
    for stage in [s for s in STAGES if s in found] + sorted(found - set(STAGES)):
        title = STAGES.get(stage, stage.capitalize())
        pages[f"api/{stage}.md"] = _stage_page(f"geoflap.{stage}", title, PACKAGE / stage)
        if stage not in STAGES:
            log.info("api/%s.md generated for a new subpackage: add it to the nav", stage)
    for uri, content in pages.items():
        files.append(File.generated(config, uri, content=content))
    return files


_LINK = re.compile(r"\[([^\]]+)\]\(([\w./-]+\.md)(#[\w-]*)?\)")


def on_page_markdown(markdown: str, page, config, files) -> str:
    if not _missing:
        return markdown
    here = posixpath.dirname(page.file.src_uri)

    def unlink(match: re.Match) -> str:
        target = posixpath.normpath(posixpath.join(here, match.group(2)))
        return match.group(1) if target in _missing else match.group(0)

    return _LINK.sub(unlink, markdown)
