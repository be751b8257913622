"""Golden cases on a Dask cluster (``golden check --cluster/--workers``): one task per case,
compared on the client in the cases' order, so the report is the one a single process writes."""

from __future__ import annotations

import contextlib
import uuid
from dataclasses import replace
from typing import Any, Iterator, Sequence

import numpy as np

from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.farm.gather import _failure, aligned
from shadertoy_cli.farm.tasks import render_golden_case, worker_gl_info
from shadertoy_cli.golden.check import CaseRunner
from shadertoy_cli.golden.manifest import Case
from shadertoy_cli.shader import locate


def absolute_case(case: Case) -> Case:
    """``case`` with its shader as an absolute path: a worker's working folder is its own."""
    return replace(case, shader=str(locate(case.shader).resolve()))


class ClusterCases(CaseRunner):
    """Renders each case as a task on ``client``'s cluster. The references' sidecars and the
    renderer notes name a worker's GL renderer, since that is what drew the frames."""

    def __init__(self, client: Any):
        self.client = client

    def renderer(self) -> dict[str, str]:
        fut = self.client.submit(worker_gl_info, key=f"shadertoy-gl-info-{uuid.uuid4().hex[:8]}")
        try:
            return fut.result()
        except Exception as e:
            raise _failure(e, "asking a worker for its GL renderer") from None

    def frames(self, cases: Sequence[Case],
               timeout: float | None) -> Iterator[list[np.ndarray] | ShadertoyError]:
        token = uuid.uuid4().hex[:8]
        futures = [self.client.submit(render_golden_case, absolute_case(case), timeout,
                                      key=f"shadertoy-golden-{i:04d}-{token}")
                   for i, case in enumerate(cases)]
        try:
            for case, fut in zip(cases, futures):
                try:
                    yield [aligned(a) for a in fut.result()]
                except ShadertoyError as e:  # the case's own failure: reported as one process
                    yield e
                except Exception as e:
                    raise _failure(e, f"golden case {case.name}") from None
        finally:
            self.client.cancel(futures)


@contextlib.contextmanager
def cluster_cases(address: str | None, workers: int | None) -> Iterator[ClusterCases]:
    """A :class:`ClusterCases` on the scheduler at ``address`` or a local cluster of
    ``workers`` processes, closed at the end."""
    from shadertoy_cli.farm.cluster import open_client

    with open_client(address, workers) as client:
        yield ClusterCases(client)
