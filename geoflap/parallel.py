"""Running work on an existing Dask cluster: one place that imports Dask's distributed
scheduler and connects to it, for the multistart scan and the morphology sweeps."""

from __future__ import annotations

from types import ModuleType
from typing import Any


def dask_distributed(purpose: str) -> ModuleType:
    """``dask.distributed``, or an ``ImportError`` saying what ``purpose`` needs and how to
    install it."""
    try:
        from dask import distributed
    except ImportError as exc:
        raise ImportError(f"{purpose} needs Dask's distributed scheduler, which is not "
                          f"installed ({exc}); install it with: pip install 'geoflap[dask]'"
                          ) from None
    return distributed


def dask_client(address: str, purpose: str) -> Any:
    """A ``dask.distributed.Client`` connected to the scheduler at ``address`` (20 s), or a
    ``ConnectionError`` naming the address and the form a scheduler prints."""
    distributed = dask_distributed(purpose)
    try:
        return distributed.Client(address, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"cannot connect to the Dask scheduler at {address!r} ({exc}); "
                              f"give the address a running scheduler prints, e.g. "
                              f"'tcp://127.0.0.1:8786'") from None
