"""executors.py: the local process pool and the Dask executor run every task exactly once, keep a
task's exception to that task, and a worker process that dies costs only its own task."""
import os

import pytest

from sumo_apf.errors import InputError
from sumo_apf.batch.executors import ExecutorSpec, open_executor

DIES_ON = 3       # the item whose worker process exits abruptly
RAISES_ON = 5     # the item whose task raises


def square_or_fail(x: int) -> int:
    """A worker task: x^2, except that item DIES_ON kills its process and RAISES_ON raises."""
    if x == DIES_ON:
        os._exit(17)
    if x == RAISES_ON:
        raise ValueError(f"no {x}")
    return x * x


def _run(spec: ExecutorSpec, items: list[int]) -> dict[int, object]:
    with open_executor(spec) as ex:
        out = list(ex.imap_unordered(square_or_fail, items))
    assert sorted(i for i, _ in out) == list(range(len(items))), "every item exactly once"
    return {items[i]: v for i, v in out}


def test_local_pool_dead_worker_costs_only_its_task():
    items = list(range(9))
    out = _run(ExecutorSpec("local", 2), items)
    assert {x: out[x] for x in items if x not in (DIES_ON, RAISES_ON)} == {
        x: x * x for x in items if x not in (DIES_ON, RAISES_ON)}
    assert type(out[DIES_ON]).__name__ == "BrokenProcessPool"
    assert isinstance(out[RAISES_ON], ValueError)


def test_dask_local_cluster_matches_local_pool():
    pytest.importorskip("dask.distributed")
    items = [0, 1, 2, 4, 5, 6]  # no dying item: Dask retries those (allowed-failures), slowly
    local = _run(ExecutorSpec("local", 2), items)
    dask = _run(ExecutorSpec("dask", 2), items)
    assert {x: v for x, v in dask.items() if x != RAISES_ON} == {
        x: v for x, v in local.items() if x != RAISES_ON}
    assert isinstance(dask[RAISES_ON], ValueError)


@pytest.mark.parametrize("kind, workers, address, needle", [
    ("threads", None, None, "threads"),
    ("local", 0, None, "workers"),
    ("local", None, "tcp://localhost:8786", "address"),
])
def test_bad_executor_spec_is_input_error(kind, workers, address, needle):
    with pytest.raises(InputError, match=needle):
        ExecutorSpec(kind, workers, address)
