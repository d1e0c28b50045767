"""Locate and run the SymPy derivations (``derivations/`` of a source checkout).

``geoflap derive`` regenerates ``geoflap/_generated/``; ``--check`` fails on stale code;
``--latex FILE`` writes the derived expressions as a LaTeX document.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from types import ModuleType

DERIVATIONS = Path(__file__).resolve().parent.parent / "derivations"


def derivations_module() -> ModuleType:
    """The ``derivations/derive.py`` driver of this checkout."""
    if not (DERIVATIONS / "derive.py").exists():
        raise RuntimeError(
            f"geoflap derive needs the source checkout's derivations/ folder next to the "
            f"package; {DERIVATIONS} does not exist (install with `pip install -e .`)"
        )
    if str(DERIVATIONS) not in sys.path:
        sys.path.insert(0, str(DERIVATIONS))
    return importlib.import_module("derive")


def run(check: bool = False, out: Path | None = None, latex: Path | None = None) -> int:
    """Regenerate (or check, or typeset) the generated code; returns an exit status."""
    mod = derivations_module()
    return mod.run(check=check, out=out or mod.DEFAULT_OUT, latex=latex)
