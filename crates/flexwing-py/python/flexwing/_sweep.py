"""``flexwing.sweep``: the library's sweep engine (design, point evaluation, CSV row format)
driven from Python, in-process on rayon threads or as Dask tasks on a cluster's workers."""

from __future__ import annotations

import io
import math
import os
from typing import Any, Mapping, Optional, Sequence, Union

from ._flexwing import Model, SweepPlan, _paper_wing_text, _parse_axis, _read_case


def _run_batch(plan: SweepPlan, points: Sequence[int]) -> list:
    """One Dask task: the CSV rows of these points, on one thread of the worker."""
    return plan.rows(list(points), jobs=1)


def _axis(path: str, values: Any) -> tuple:
    if isinstance(values, str):
        return _parse_axis(path, values)
    vals = [float(v) for v in (values if hasattr(values, "__iter__") else [values])]
    return (path, vals, False)


def _case(case: Union[None, str, os.PathLike, Model]) -> tuple:
    """(text, file, sets) of the case: a file, a Model (its with_set edits stay), or None for
    the built-in paper wing."""
    if case is None:
        return (_paper_wing_text(), None, [])
    if isinstance(case, Model):
        return case._case()
    path = os.fspath(case)
    return (_read_case(path), path, [])


def _worker_threads(client: Any) -> int:
    info = client.scheduler_info()
    workers = info.get("workers", {})
    return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))


def sweep(
    case: Union[None, str, os.PathLike, Model],
    axes: Mapping[str, Any],
    analysis: str = "flutter",
    design: str = "grid",
    samples: int = 100,
    seed: int = 1,
    modes: Optional[int] = None,
    count: Optional[int] = None,
    client: Any = None,
    jobs: Optional[int] = None,
    batch_size: Optional[int] = None,
):
    """One analysis at every point of a parameter design: ``flexwing sweep`` from Python.

    Returns a pandas DataFrame with the columns and values of ``flexwing sweep``'s CSV
    (``point``, the axis paths, the analysis's columns, ``error``), one row per point in point
    order; a point that fails has its message in ``error``, as in the CSV.

    case: a case file, a :class:`Model` (its ``with_set`` edits apply to every point), or None
      for the built-in paper wing.
    axes: ``{path: values}``; values a sequence of floats or the CLI's ``A:B:N``,
      ``A:B:N:log``, ``V1,V2,…`` string (the same numbers as ``--set path=A:B:N``).
    analysis: ``"flutter"`` (p-k, strip theory, the case's speed range and density; ``modes``
      [10]) or ``"modes"`` (the lowest ``count`` [6] natural frequencies).
    design: ``"grid"`` (last axis fastest), ``"random"`` or ``"lhs"`` (``samples`` points from
      ``seed``).
    client: a ``dask.distributed.Client``: the points run as Dask tasks on its workers, in
      batches of ``batch_size`` points [default: about 4 tasks per worker thread]; None: in
      this process on ``jobs`` threads [default: all cores].

    Ctrl-C stops the sweep between points: the ``KeyboardInterrupt`` raised has the points that
    finished, each whole, as ``e.partial`` (the DataFrame of those rows, in point order).
    """
    import pandas as pd  # noqa: F401  (needed for the frame; fails before any work without it)

    text, file, sets = _case(case)
    axis_list = [_axis(p, v) for p, v in axes.items()]
    plan = SweepPlan(
        text, file, sets, axis_list, analysis, count=count, modes=modes,
        design=design, samples=samples, seed=seed,
    )
    try:
        rows = _run(plan, client, jobs, batch_size)
    except BaseException as e:
        # Ctrl-C keeps what was computed: the finished points, each whole, as ``e.partial``.
        done = getattr(e, "_flexwing_rows", None)
        if done is None:
            raise
        e.partial = _frame(plan, done)
        message = (
            f"flexwing.sweep: interrupted with {len(done)} of {len(plan)} points computed; "
            "they are in this exception's .partial (a DataFrame)"
        )
        if hasattr(e, "add_note"):
            e.add_note(message)
        raise
    return _frame(plan, rows)


def _run(plan: SweepPlan, client: Any, jobs: Optional[int], batch_size: Optional[int]) -> list:
    """The CSV rows of every point; on an interrupt the exception raised has the rows of the
    points that finished as ``_flexwing_rows``."""
    if client is not None and jobs is not None:
        raise ValueError("jobs: applies without a Dask client only (hint: the cluster's workers set the parallelism)")
    if client is not None and batch_size is not None and batch_size < 1:
        raise ValueError(f"batch_size: must be >= 1, got {batch_size}")
    # Fail fast, as the CLI: point 0 first; an error there is the whole sweep's.
    try:
        first = plan.check()
    except KeyboardInterrupt as e:
        e._flexwing_rows = []
        raise
    rest = list(range(1, len(plan)))
    if client is None:
        try:
            return [first] + (plan.rows(rest, jobs=jobs) if rest else [])
        except BaseException as e:
            if hasattr(e, "_flexwing_rows"):
                e._flexwing_rows = [first] + e._flexwing_rows
            raise
    threads = _worker_threads(client)
    size = batch_size or max(1, math.ceil(len(rest) / (4 * threads)))
    batches = [rest[i : i + size] for i in range(0, len(rest), size)]
    rows = [first]
    if batches:
        remote = client.scatter(plan, broadcast=True)
        futures = client.map(_run_batch, [remote] * len(batches), batches, pure=False)
        try:
            for part in client.gather(futures):
                rows.extend(part)
        except KeyboardInterrupt as e:
            # The batches that finished are kept; the others are cancelled on the cluster.
            finished = [f for f in futures if f.status == "finished"]
            client.cancel([f for f in futures if f.status != "finished"])
            for f in finished:
                rows.extend(f.result())
            e._flexwing_rows = rows
            raise
    return rows


def _frame(plan: SweepPlan, rows: list):
    """The rows as the DataFrame pandas reads from the CLI's CSV, in point order."""
    import pandas as pd

    rows = sorted(rows, key=lambda r: int(r[0]))
    # Through the CSV text, so the frame has exactly the dtypes and values pandas reads from the
    # CLI's file (empty cells NaN, numbers parsed the same way).
    buf = io.StringIO()
    buf.write(",".join(plan.header) + "\n")
    for r in rows:
        buf.write(",".join(r) + "\n")
    buf.seek(0)
    return pd.read_csv(buf)
