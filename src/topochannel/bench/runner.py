"""The benchmark runner: every (scenario, method) pair in closed loop, in parallel, written as it finishes.

Outputs in ``out``:

- ``runs.jsonl``: one line per finished run, the full :class:`topochannel.sim.RunLog` record, appended as each run
  finishes. An interrupted benchmark keeps them; the same call again skips the pairs found there.
- ``runs.csv``: one row per run (:data:`topochannel.bench.report.CSV_FIELDS`), sorted by method and scenario.
- ``summary.json``: ``{"methods": {method: metrics}, "config": ..., "sim": ..., ...}``; metrics per
  :func:`topochannel.sim.summarize`, rates as fractions.
- ``results.md``: a Markdown table, with the paper's figures beside ours when ``paper`` is given.
- ``chart.png``: the four paper metrics per method, the paper's values marked beside ours.
- ``bench.json``: the planner and simulator configuration of the runs; a later call on the same ``out`` with
  another configuration is refused rather than mixing results.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import signal
import socket
import threading
import time
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..config import METHODS, PlannerConfig, check_methods, is_finite_number
from ..errors import InvalidConfigError, TopochannelError, check_option
from ..formats import load_scenario, scenario_to_dict
from ..scenario import Scenario, repeated_name
from ..sim import RunLog, SimConfig, simulate, summarize
from ..sim.simulator import RecordError, loop_configs
from ..synthetic import synthetic_scenario
from .report import CSV_FIELDS, csv_row, json_safe, markdown_table

__all__ = ["run_benchmark", "warm_up", "BenchResult", "BenchOutputError", "BenchRunError"]


class BenchOutputError(TopochannelError):
    """An output directory that holds runs of another configuration, or a damaged run record."""


class BenchRunError(TopochannelError):
    """A run that raised one of the library's errors (a scenario that cannot be simulated); the message names the
    scenario and the method, ``__cause__`` is the error where the run was made in this process."""


@dataclass
class BenchResult:
    """What :func:`run_benchmark` produced.

    Attributes
    ----------
    logs : list of RunLog
        Every run, sorted by method and scenario (resumed ones included).
    summary : dict
        The content of ``summary.json``, with NaN (and inf) where the file has null.
    out : Path
    ran, resumed : int
        Runs done by this call, and runs found already done.
    wall_time_s : float
        Wall time of this call, s.
    """

    logs: list
    summary: dict
    out: Path
    ran: int
    resumed: int
    wall_time_s: float


_BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextmanager
def _single_thread_blas():
    """Start worker processes with one BLAS thread each (unless the caller set these variables).

    The planner's arrays are small; a threaded BLAS spends more time waking its threads than computing, and on a
    busy machine a plan becomes ten times slower. Workers are spawned (not forked) so they read this at start.
    """
    saved = {k: os.environ.get(k) for k in _BLAS_THREADS}
    for k in _BLAS_THREADS:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _ignore_interrupts() -> None:
    """Workers leave Ctrl-C to the parent, which keeps the finished runs and stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


_WARM: set = set()  # (method, config) pairs this process has warmed up with (or tried to)
_WARM_LOCK = threading.Lock()  # a dask worker may run several tasks at once in threads
WARM_UP_SEED = 9  # a synthetic scenario whose first cycles reach the kinetic update and its exact rounds
WARM_UP_CYCLES = 3
FIRST_DEFAULTS = {"sim.warm_start": False}  # each setting whose default changed after it was added, and its first
# default: what a folder's runs used if its bench.json predates the setting


def warm_up(method: str, config: PlannerConfig) -> None:
    """A few closed-loop cycles of synthetic scenario :data:`WARM_UP_SEED`, once per process, method and
    configuration, so that the compiled kernels are loaded (from numba's cache: 0.2-0.4 s) before a run's first
    cycle is timed, not in it; for a planner in a timed loop of one's own too. Warm-started, so that the cycles after
    the first load the kernels of a carried mesh, and on a scene whose cycles reach the exact rounds, which a scene's
    own first plans may not. Whatever goes wrong in its cycles is left to the runs themselves to meet and report;
    a method or configuration that is none is refused (:class:`topochannel.InvalidConfigError`).

    Parameters
    ----------
    method : str
        One of :data:`topochannel.config.METHODS`.
    config : PlannerConfig

    Returns
    -------
    None

    Raises
    ------
    InvalidConfigError
        For a method that is not one of :data:`~topochannel.config.METHODS`, or a ``config`` that is not a
        :class:`~topochannel.PlannerConfig`.
    """
    check_option("method", method, METHODS)
    if not isinstance(config, PlannerConfig):
        raise InvalidConfigError(f"config must be a PlannerConfig, got {type(config).__name__}")
    with _WARM_LOCK:
        if (method, config) in _WARM:
            return
        try:
            simulate(synthetic_scenario(WARM_UP_SEED), method, config,
                     SimConfig(max_cycles=WARM_UP_CYCLES, warm_start=True))  # its later cycles carry the mesh on
        except Exception:  # noqa: BLE001 - a warm-up must not stop a benchmark; its runs report their own errors
            pass
        _WARM.add((method, config))


def _run_one(scenario: Scenario, method: str, config: PlannerConfig, sim: SimConfig) -> dict:
    warm_up(method, config)
    try:
        return simulate(scenario, method, config, sim).to_record()
    except TopochannelError as exc:
        raise BenchRunError(f"scenario {scenario.name!r}, {method}: {exc}") from exc


def _load_done(path: Path) -> dict:
    """Finished runs (RunLog) by (scenario, method); a torn last line (an interrupted write) is cut off."""
    done: dict = {}
    if not path.exists():
        return done
    raw = path.read_bytes()
    good_end = 0
    for number, line in enumerate(raw.splitlines(keepends=True), 1):
        try:
            log = RunLog.from_record(json.loads(line))  # every field a run record has, or refused below
            done[(log.scenario, log.method)] = log
        # ValueError: JSON's, or a decoding error; RecursionError: JSON nested too deeply to read
        except (ValueError, KeyError, TypeError, AttributeError, RecursionError) as exc:
            if line.endswith(b"\n"):  # a complete line that is not a record: refuse rather than drop it
                why = f" ({exc})" if isinstance(exc, RecordError) else ""
                raise BenchOutputError(f"{path}: line {number} is not a run record{why}") from None
            break
        good_end += len(line)
    if good_end < len(raw):
        with open(path, "r+b") as fh:
            fh.truncate(good_end)
    return done


def _check_settings(out: Path, settings: dict) -> None:
    f = out / "bench.json"
    if f.exists():
        try:
            old = json.loads(f.read_bytes())
        except (ValueError, RecursionError) as exc:  # JSON's, a decoding error, or nested too deeply
            raise BenchOutputError(f"{f}: not a benchmark's settings ({exc}); use another --out or delete it") from None
        if not isinstance(old, dict):
            raise BenchOutputError(f"{f}: not a benchmark's settings (a JSON {type(old).__name__}); use another --out "
                                   "or delete it")
        if old != settings:
            # A setting the folder's runs predate counts as the value those runs used: its first default.
            flat_old, flat_new = _flatten(old), _flatten(settings)
            default = {"config": PlannerConfig().to_dict(), "sim": asdict(SimConfig())}
            defaults = {**_flatten(json.loads(json.dumps(default))), **FIRST_DEFAULTS}
            # Settings that change only the time (the backend, the warm start) count too: a folder's latencies
            # are of one setting.
            diff = sorted(k for k in set(flat_old) | set(flat_new)
                          if flat_old.get(k, defaults.get(k)) != flat_new.get(k, defaults.get(k)))
            if diff:
                raise BenchOutputError(f"{out} holds runs made with other settings ({', '.join(diff)}); "
                                       f"use another --out or delete it")
    else:
        f.write_text(json.dumps(settings, indent=1) + "\n", encoding="utf-8")


def scenario_digest(scenario: Scenario) -> str:
    """A digest (hex) of everything a scenario file holds of ``scenario``: the same for the same scenario.

    Parameters
    ----------
    scenario : Scenario

    Returns
    -------
    str
        32 hexadecimal digits: the first half of the SHA-256 of :func:`~topochannel.formats.scenario_to_dict`'s
        JSON with sorted keys (meta values JSON cannot hold are taken as their ``str``).

    Raises
    ------
    InvalidConfigError
        For a ``meta`` whose keys cannot be sorted (text beside numbers) or that is nested past Python's recursion
        limit (were Python's ``TypeError`` and ``RecursionError``).
    """
    try:
        text = json.dumps(scenario_to_dict(scenario), sort_keys=True, default=str)
    except (TypeError, ValueError, RecursionError) as exc:  # the rest of the dict is checked numbers and text
        raise InvalidConfigError(f"scenario {scenario.name!r}: its meta cannot be read for its digest "
                                 f"({str(exc)[:120] or type(exc).__name__})") from None
    return hashlib.sha256(text.encode()).hexdigest()[:32]


def _check_scenarios(out: Path, new: dict[str, str]) -> None:
    """Refuse scenarios (``new``: their digests by name) whose name the folder's runs have for another scenario
    (other tracks, task or loader options under one name), and note the new ones in ``scenarios.json``. A folder
    whose runs predate the file takes its scenarios as they are now."""
    f = out / "scenarios.json"
    known = {}
    if f.exists():
        try:
            known = json.loads(f.read_bytes())
        except (ValueError, RecursionError) as exc:
            raise BenchOutputError(f"{f}: not a benchmark's scenario digests ({exc}); use another --out or delete "
                                   "it") from None
        if not (isinstance(known, dict) and all(isinstance(v, str) for v in known.values())):
            raise BenchOutputError(f"{f}: not a benchmark's scenario digests; use another --out or delete it")
    other = sorted(n for n, d in new.items() if known.get(n, d) != d)
    if other:
        more = f" and {len(other) - 3} more" if len(other) > 3 else ""
        raise BenchOutputError(f"{out} holds runs of other scenarios by the names {', '.join(map(repr, other[:3]))}"
                               f"{more} (other tracks, task or loader options); use another --out or delete it")
    if not set(new) <= set(known):
        f.write_text(json.dumps({**known, **new}, indent=1, sort_keys=True) + "\n", encoding="utf-8")


def _flatten(d: dict, prefix: str = "") -> dict:
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def run_benchmark(scenarios: Sequence, methods: Sequence[str] = METHODS, config: PlannerConfig | None = None,
                  out: str | Path = "bench-out", jobs: int | None = None, sim: SimConfig | None = None,
                  scheduler: str | None = None, paper: dict | None = None, paper_name: str = "paper",
                  progress: bool = True, chart: bool = True) -> BenchResult:
    """Run every method on every scenario in closed loop and write the outputs.

    Parameters
    ----------
    scenarios : sequence of Scenario or path
        Scenario objects, or scenario files (read and validated before any run starts). Names must be unique.
    methods : sequence of str
        Each one of ``"channel-sequence"``, ``"timed-astar"``, ``"astar"``.
    config : PlannerConfig, optional
    out : path
        Output directory (created). Pairs already recorded there are not run again.
    jobs : int, optional
        Worker processes (spawned, one BLAS thread each); default all cores.
    sim : SimConfig, optional
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://HOST:PORT``): the runs go to its cluster instead of local processes
        (needs the ``dask`` extra).
    paper : dict, optional
        ``{method: {metric: value}}`` of reference figures for the table and the chart, e.g.
        ``PAPER_RESULTS["synthetic"]``.
    paper_name : str
        Label of the reference figures.
    progress : bool
        Show a progress bar (on stderr).
    chart : bool
        Write ``chart.png``.

    Returns
    -------
    BenchResult

    Raises
    ------
    InvalidConfigError
        For an unknown method, no scenarios, duplicate scenario names or a bad ``jobs``; with ``scheduler``,
        where ``dask.distributed`` is not installed or the scheduler cannot be reached. Before anything is
        written: for ``methods`` that are not a str or a sequence of them (None), an ``out`` that is not a str or
        a path (None, an int) or is a file (or lies under one), a ``scheduler`` that is not a non-empty str, or a
        ``progress`` or ``chart`` that is not a bool (were Python's TypeError and FileExistsError, dask's error,
        and any value taken as a flag).
    ScenarioFormatError
        For a malformed scenario file.
    FileNotFoundError
        For a scenario file that does not exist.
    BenchOutputError
        When ``out`` holds runs made with another configuration, or of another scenario by one of these names;
        or where its ``bench.json``, ``scenarios.json`` or a complete line of ``runs.jsonl`` is not what a
        benchmark writes.
    BenchRunError
        For a run that raised one of the library's errors, naming its scenario and method (the runs finished
        before it are kept in ``runs.jsonl``).
    """
    t_start = time.perf_counter()
    cfg, sim = loop_configs(config, sim)
    methods = list(check_methods(methods))
    if isinstance(scenarios, (Scenario, str, bytes, os.PathLike)) or not isinstance(scenarios, Iterable):
        raise InvalidConfigError(f"scenarios must be a sequence of Scenario objects or paths, got one "
                                 f"{type(scenarios).__name__}")
    items = []
    for s in scenarios:
        if not isinstance(s, (Scenario, str, os.PathLike)):
            raise InvalidConfigError(f"scenarios must be Scenario objects or paths, got {type(s).__name__}")
        items.append(s if isinstance(s, Scenario) else load_scenario(s))
    if not items:
        raise InvalidConfigError("scenarios: give at least one")
    _check_paper(paper, paper_name)
    twice = repeated_name(items)
    if twice is not None:
        raise InvalidConfigError(f"scenarios: the name {twice[0]!r} is used twice; runs are keyed by scenario name")
    if jobs is not None and not (is_finite_number(jobs) and int(jobs) == jobs and jobs >= 1):
        raise InvalidConfigError(f"jobs={jobs!r} must be a whole number >= 1")
    jobs = os.cpu_count() or 1 if jobs is None else int(jobs)
    if scheduler is not None and not (isinstance(scheduler, str) and scheduler.strip()):
        raise InvalidConfigError(f"scheduler must be a Dask scheduler's address (tcp://HOST:PORT) or None, got "
                                 f"{scheduler!r}")
    for name, flag in (("progress", progress), ("chart", chart)):
        if not isinstance(flag, (bool, np.bool_)):
            raise InvalidConfigError(f"{name} must be True or False, got {flag!r}")
    if not isinstance(out, (str, os.PathLike)) or not str(out).strip():
        raise InvalidConfigError(f"out must be a folder's path, a str or a path, got {out!r}")
    there = next((p for p in (Path(out), *Path(out).parents) if p.exists()), None)
    if there is not None and not there.is_dir():
        raise InvalidConfigError(f"out={str(out)!r}: {str(there)!r} is a file, not a folder")
    if scheduler is not None:
        _probe_scheduler(scheduler)

    digests = {s.name: scenario_digest(s) for s in items}  # a meta it cannot read, refused before a write

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    _check_settings(out, {"config": cfg.to_dict(), "sim": asdict(sim)})
    _check_scenarios(out, digests)
    runs_path = out / "runs.jsonl"
    done = _load_done(runs_path)
    wanted = {(s.name, m) for s in items for m in methods}
    resumed = len(wanted & set(done))
    # Longest runs first (channel-sequence plans cost most) so the pool's tail is short.
    order = sorted(methods, key=lambda m: METHODS.index(m))
    todo = [(s, m) for m in order for s in items if (s.name, m) not in done]

    ran = 0
    with open(runs_path, "a", encoding="utf-8") as fh, \
            tqdm(total=len(wanted), initial=resumed, desc="runs", unit="run", disable=not progress,
                 dynamic_ncols=True) as bar:
        def keep(rec: dict) -> None:
            nonlocal ran
            fh.write(json.dumps(rec) + "\n")
            fh.flush()
            done[(rec["scenario"], rec["method"])] = RunLog.from_record(rec)
            ran += 1
            bar.update(1)

        if not todo:
            pass
        elif scheduler:
            _run_dask(scheduler, todo, cfg, sim, keep)
        else:
            with _single_thread_blas():
                pool = ProcessPoolExecutor(max_workers=min(jobs, len(todo)), mp_context=get_context("spawn"),
                                           initializer=_ignore_interrupts)
            try:
                futures = [pool.submit(_run_one, s, m, cfg, sim) for s, m in todo]
                for f in as_completed(futures):
                    keep(f.result())
            except BaseException:
                # Ctrl-C (or an error): what finished is on disk already; drop the rest at once.
                workers = list(getattr(pool, "_processes", {}).values())
                pool.shutdown(wait=False, cancel_futures=True)
                for w in workers:
                    w.terminate()
                raise
            pool.shutdown(wait=True)

    logs = sorted((done[k] for k in wanted), key=lambda g: (g.method, g.scenario))
    wall = time.perf_counter() - t_start
    summary = write_outputs(logs, out, cfg, sim, paper, paper_name, chart,
                            {"ran": ran, "resumed": resumed, "wall_time_s": wall, "jobs": jobs,
                             "scheduler": scheduler})
    return BenchResult(logs, summary, out, ran, resumed, wall)


def _check_paper(paper, name) -> None:
    """Refuse reference figures that are not ``{method: {metric: number}}``, or a label that is no str, before
    any run (they are read when the outputs are written, after every run)."""
    if not isinstance(name, str):
        raise InvalidConfigError(f"paper_name must be a str, got {type(name).__name__}")
    if paper is None:
        return
    if not isinstance(paper, dict):
        raise InvalidConfigError(f"paper must be a dict of methods' figures, got {type(paper).__name__}")
    for method, figures in paper.items():
        if not isinstance(figures, dict) or not all(isinstance(k, str) and is_finite_number(v)
                                                    for k, v in figures.items()):
            raise InvalidConfigError(f"paper[{method!r}] must be a dict of metric names to numbers, got "
                                     f"{figures!r}")


SCHEDULER_PROBE_TIMEOUT = 5.0  # s: the TCP connect that must succeed before dask's own 30 s of retries


def _probe_scheduler(address: str, timeout: float = SCHEDULER_PROBE_TIMEOUT) -> None:
    """Raise :class:`InvalidConfigError` at once for an ``address`` whose port is outside 1-65535, and for a TCP one
    (``tcp://HOST:PORT`` or ``HOST:PORT``) without a port or where nothing listens: dask tried each until its 30 s
    timeout, or failed after the output folder was made. Other schemes (``tls://``, ``inproc://``, ...) are
    otherwise left to dask."""
    scheme, _, rest = address.strip().rpartition("://")
    match = re.fullmatch(r"\[?([^/\[\]]*?)\]?:(\d+)/?", rest)
    if match is not None and not 0 < int(match.group(2)) < 65536:
        raise InvalidConfigError(f"scheduler {address!r}: port {int(match.group(2))} is not in 1-65535")
    if scheme not in ("", "tcp"):
        return
    if match is None:
        raise InvalidConfigError(f"scheduler {address!r}: cannot connect (no port: give tcp://HOST:PORT)")
    host = match.group(1) or "127.0.0.1"
    try:
        socket.create_connection((host, int(match.group(2))), timeout=timeout).close()
    except OSError as exc:  # refused, an unknown host, no route, or no answer within the timeout
        reason = exc.strerror or str(exc) or type(exc).__name__
        raise InvalidConfigError(f"scheduler {address!r}: cannot connect to {host}:{match.group(2)} ({reason})") \
            from None


def _run_dask(address: str, todo: list, cfg: PlannerConfig, sim: SimConfig, keep) -> None:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError:
        raise InvalidConfigError("--scheduler needs dask.distributed: pip install 'topochannel[dask]'") from None
    try:
        client = Client(address, timeout=30)
    except (OSError, TimeoutError, ValueError) as exc:  # ValueError: an address that is none (no port, ...)
        raise InvalidConfigError(f"scheduler {address!r}: cannot connect ({exc})") from None
    with client:
        futures = [client.submit(_run_one, s, m, cfg, sim, pure=False) for s, m in todo]
        try:
            for f in dask_completed(futures):
                keep(f.result())
        except BaseException:
            client.cancel(futures)
            raise


def write_outputs(logs: list, out: str | Path, cfg: PlannerConfig, sim: SimConfig, paper: dict | None = None,
                  paper_name: str = "paper", chart: bool = True, run_info: dict | None = None) -> dict:
    """Write ``runs.csv``, ``summary.json``, ``results.md`` (and ``chart.png``) for ``logs``; returns the summary.

    Parameters
    ----------
    logs : list of RunLog
        The rows of ``runs.csv``, in this order.
    out : path
        An existing directory; the files in it are replaced.
    cfg : PlannerConfig
    sim : SimConfig
        Recorded in the summary.
    paper : dict, optional
        ``{method: {metric: value}}`` of reference figures for the table, the chart and the summary.
    paper_name : str
        Label of the reference figures.
    chart : bool
        Write ``chart.png`` too.
    run_info : dict, optional
        Stored as the summary's ``run`` (for :func:`run_benchmark`: runs done, resumed, wall time in s, jobs,
        scheduler).

    Returns
    -------
    dict
        ``methods`` (:func:`topochannel.sim.summarize` of ``logs``), ``scenarios`` (the number of scenario names),
        ``config``, ``sim``, ``run`` and, with ``paper``, ``paper`` (``name`` and ``methods``). Its non-finite
        floats are written to ``summary.json`` as null, but kept in the dict returned.

    Raises
    ------
    OSError
        Where a file cannot be written.
    """
    out = Path(out)
    with open(out / "runs.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=CSV_FIELDS)
        w.writeheader()
        for g in logs:
            w.writerow(csv_row(g))
    methods = summarize(logs)
    summary = {"methods": methods, "scenarios": len({g.scenario for g in logs}),
               "config": cfg.to_dict(), "sim": asdict(sim), "run": run_info or {}}
    if paper:
        summary["paper"] = {"name": paper_name, "methods": paper}
    (out / "summary.json").write_text(json.dumps(json_safe(summary), indent=1) + "\n", encoding="utf-8")
    (out / "results.md").write_text(markdown_table(methods, paper, paper_name), encoding="utf-8")
    if chart:
        from ..plot.bench_chart import bench_chart

        bench_chart(methods, out / "chart.png", paper, paper_name)
    return summary
