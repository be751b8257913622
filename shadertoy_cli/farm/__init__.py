"""Render farms on Dask distributed: a render's frames (or golden cases) split into tasks.

Nothing here runs unless a user asks for a cluster (``--cluster ADDRESS`` or ``--workers N``);
the single-process render never imports it. Dask is an optional extra
(``pip install 'shadertoy-cli[cluster]'``).

- :mod:`.plan`: the client's planning: which frames each task draws, which task's end state
  the next one starts from.
- :mod:`.tasks`: what runs on a Dask worker, through the public render API; each Dask worker
  process keeps one GL worker process (and context) for all its tasks.
- :mod:`.cluster`: connecting to a scheduler or starting a local cluster, with clear errors.
- :mod:`.gather`: submitting the tasks a window at a time and handing the frames back in order.

See docs/scaling.md.
"""

from __future__ import annotations

from typing import Any

from shadertoy_cli.errors import ClusterError

#: The install command the errors name.
EXTRA = "pip install 'shadertoy-cli[cluster]'"


def require_dask(option: str = "--cluster/--workers") -> Any:
    """The ``distributed`` module, or a one-line error naming the extra that brings it."""
    try:
        import distributed
    except ImportError:
        raise ClusterError(f"{option} needs Dask distributed, which is not installed: "
                           f"{EXTRA}") from None
    return distributed
