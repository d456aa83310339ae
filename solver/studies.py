"""Analyses over a case: the plan → chunks → samples → reduce contract used by the workers.

An analysis (deterministic speed sweep, or the paper's stochastic study of §6.3) is
split by :func:`plan` into :class:`Chunk` s that can run anywhere, in any order and
alone (:func:`run_chunk`, no shared RNG state: every point is derived from the analysis
and the case); their :class:`Sample` s are combined by :func:`reduce` into JSON-ready
tables (paper Tables 4–5), PDEM densities (eqs 28–31, Figs 9–11), extreme-value
distributions, random resonance (eqs 17–18, Figs 12–13) and screening (Fig. 14).

SI units inside; a name carrying a unit (``speed_kmh``) is the only other unit.
"""

from __future__ import annotations

import base64
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Annotated, Any, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, TypeAdapter, ValidationError, model_validator

from .case import Case, Span, TenDofVehicle
from .errors import BlowUpError, StabilityError
from .resonance import bridge_frequency_hz, characteristic_interval, resonance_speeds
from .response import Response
from .simulate import KMH, Cancelled, simulate_batch
from .stochastic import (
    CODE_LIMITS,
    NonPhysicalParameterError,
    PointSet,
    RandomParameter,
    code_limit_exceedances,
    extreme_value_distribution,
    paper_random_parameters,
    pdem_density,
    pdem_statistics,
    representative_point_set,
    weighted_moments,
)
from .system import geometry_signature

MAX_SPEED_KMH = 600.0
MAX_SPEEDS = 1000
MAX_POINTS = 10_000
MAX_HISTORY_POINTS = 5000  # per stored history (stride decimation of the 1 kHz record)
RESONANCE_SPEED_ROUNDING_KMH = 0.1  # random-resonance points whose v_br rounds alike share a batch
MEAN_POINT = -1  # Sample.point of the mean-parameter ("deterministic analysis") passage

Speed = Annotated[float, Field(gt=0, le=MAX_SPEED_KMH, allow_inf_nan=False)]
ResponseName = Literal["bridge_displacement", "bridge_acceleration", "bridge_acceleration_filtered",
                       "carbody_acceleration"]
ChunkKind = Literal["deterministic", "points", "monte_carlo", "resonance"]


@dataclass(frozen=True)
class ResponseInfo:
    """A response of the study: its passage maximum and the history its PDEM is built on."""

    maximum: str  # key of Response.maxima() (over all spans / all cars, every step)
    history: str  # key of Sample.histories (monitored span / last car)
    unit: str


RESPONSES: dict[str, ResponseInfo] = {
    "bridge_displacement": ResponseInfo("bridge_displacement_max", "bridge_displacement", "m"),
    "bridge_acceleration": ResponseInfo("bridge_acceleration_max", "bridge_acceleration", "m/s^2"),
    "bridge_acceleration_filtered": ResponseInfo("bridge_acceleration_filtered_max", "bridge_acceleration_filtered",
                                                 "m/s^2"),
    # the paper's Fig. 8: the last car is the most excited one when the bridges resonate
    "carbody_acceleration": ResponseInfo("carbody_acceleration_max", "carbody_acceleration_last", "m/s^2"),
}


# ============================================================================ analysis models
class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class SpeedRange(_Model):
    """Speeds from_kmh, from_kmh + step_kmh, … up to to_kmh (inclusive)."""

    from_kmh: Speed
    to_kmh: Speed
    step_kmh: Annotated[float, Field(gt=0, allow_inf_nan=False)]

    @model_validator(mode="after")
    def _ordered(self) -> "SpeedRange":
        if self.to_kmh < self.from_kmh:
            raise ValueError(f"to_kmh = {self.to_kmh} must be >= from_kmh = {self.from_kmh}")
        ratio = (self.to_kmh - self.from_kmh) / self.step_kmh
        if not ratio < MAX_SPEEDS:  # also catches an infinite ratio from a vanishing step
            raise ValueError(f"step_kmh = {self.step_kmh} gives more than {MAX_SPEEDS} speeds, the most allowed")
        return self

    def speeds(self) -> list[float]:
        n = math.floor((self.to_kmh - self.from_kmh) / self.step_kmh + 1e-9) + 1
        return [round(self.from_kmh + i * self.step_kmh, 9) for i in range(n)]


def _check_speed_list(speeds: list[float] | None, name: str) -> None:
    if speeds is not None and len(set(speeds)) != len(speeds):
        raise ValueError(f"{name}: speeds must not repeat, got {speeds}")


class _SpeedsMixin(_Model):
    speeds_kmh: Annotated[list[Speed], Field(min_length=1, max_length=MAX_SPEEDS)] | None = None
    sweep: SpeedRange | None = None

    def speeds(self) -> list[float]:
        """The analysis speeds [km/h], in the given order."""
        return [float(v) for v in self.speeds_kmh] if self.speeds_kmh is not None else self.sweep.speeds()


class DeterministicAnalysis(_SpeedsMixin):
    """Speed–response curves of the case as given (paper §6.2, Figs 4 and 6)."""

    kind: Literal["deterministic"] = "deterministic"

    @model_validator(mode="after")
    def _one_speed_source(self) -> "DeterministicAnalysis":
        if (self.speeds_kmh is None) == (self.sweep is None):
            raise ValueError("speeds_kmh, sweep: give exactly one of the two")
        _check_speed_list(self.speeds_kmh, "speeds_kmh")
        return self


class MonteCarloSettings(_Model):
    """Plain Monte Carlo samples for comparison with the PDEM (at ``speeds_kmh``, default the PDF speeds)."""

    n_samples: int = Field(500, ge=2, le=MAX_POINTS)
    seed: int = Field(1, ge=0)
    speeds_kmh: Annotated[list[Speed], Field(min_length=1)] | None = None


class ScreeningSettings(_Model):
    """Paper §6.3 screening: v_br > v0 and R_sto / R_det <= alpha for every chosen response."""

    v0_kmh: Speed = 400.0
    alpha: float = Field(0.8, gt=0, allow_inf_nan=False)


class StochasticAnalysis(_SpeedsMixin):
    """The paper's stochastic resonance study (§6.3): NTM points (eqs 22–27) and PDEM (eqs 28–31).

    ``speeds_kmh`` or ``sweep`` (default: the paper's 300–400 km/h, step 10);
    ``pdf_speeds_kmh`` must be among the speeds (default: the speed closest to 340 km/h);
    ``pdf_skip_s``: the start of the passage left out of the PDFs (the paper omits 1 s).
    """

    kind: Literal["stochastic"] = "stochastic"
    random_parameters: Annotated[list[RandomParameter], Field(min_length=1)] = Field(
        default_factory=paper_random_parameters)
    n_points: int = Field(144, ge=1, le=MAX_POINTS)
    method: Literal["glp", "mc"] = "glp"
    r0_squared: float | None = Field(1.2, gt=0, allow_inf_nan=False, description="sphere sieving, eq. 23")
    lam: float | None = Field(3.0, gt=0, allow_inf_nan=False, description=(
        "truncation λ of the affine map, eq. 24; 3 reproduces the paper's spread of resonant speeds "
        "(225.7-455.9 km/h, Fig. 12); null = inverse-CDF map"))
    rearrange: bool = Field(False, description="GF-discrepancy rearrangement of the points")
    seed: int = Field(0, ge=0)
    pdf_speeds_kmh: list[Speed] = Field(default_factory=lambda: [340.0])
    pdf_skip_s: float = Field(1.0, ge=0, allow_inf_nan=False)
    pdf_times: int = Field(200, ge=3, le=2000)
    pdf_cells: int = Field(120, ge=10, le=1000)
    responses: Annotated[list[ResponseName], Field(min_length=1)] = Field(
        default_factory=lambda: ["bridge_displacement", "bridge_acceleration", "carbody_acceleration"])
    random_resonance: bool = True
    monte_carlo: MonteCarloSettings | None = None
    screening: ScreeningSettings | None = None
    block_size: int = Field(24, ge=1, le=1000)
    max_failed_fraction: float = Field(0.1, ge=0, le=1)

    @model_validator(mode="before")
    @classmethod
    def _defaults(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        data = dict(data)
        if data.get("speeds_kmh") is None and data.get("sweep") is None:
            data["sweep"] = {"from_kmh": 300.0, "to_kmh": 400.0, "step_kmh": 10.0}
        if "pdf_speeds_kmh" not in data:
            try:
                speeds = _SpeedsMixin.model_validate(
                    {k: data[k] for k in ("speeds_kmh", "sweep") if data.get(k) is not None}).speeds()
            except ValidationError:
                return data  # the field validators report the speeds
            data["pdf_speeds_kmh"] = [min(speeds, key=lambda v: abs(v - 340.0))]
        return data

    @model_validator(mode="after")
    def _consistent(self) -> "StochasticAnalysis":
        if self.speeds_kmh is not None and self.sweep is not None:
            raise ValueError("speeds_kmh, sweep: give exactly one of the two")
        _check_speed_list(self.speeds_kmh, "speeds_kmh")
        speeds = self.speeds()
        for name, values in (("pdf_speeds_kmh", self.pdf_speeds_kmh),
                             ("monte_carlo.speeds_kmh", self.monte_carlo_speeds())):
            missing = [v for v in values if _speed_index(speeds, v) is None]
            if missing:
                raise ValueError(f"{name}: {missing} km/h are not among the analysis speeds {speeds}")
        if len(set(self.responses)) != len(self.responses):
            raise ValueError(f"responses: must not repeat, got {self.responses}")
        if self.screening is not None and not self.random_resonance:
            raise ValueError("screening: needs random_resonance = true (it screens the resonance responses)")
        if self.method == "glp" and self.r0_squared is None and self.n_points < 3:
            raise ValueError(f"n_points: the glp method without sieving needs >= 3 points, got {self.n_points}")
        paths = [p.path for p in self.random_parameters]
        if len(set(paths)) != len(paths):
            raise ValueError(f"random_parameters: each path may appear once, got {paths}")
        return self

    def monte_carlo_speeds(self) -> list[float]:
        if self.monte_carlo is None:
            return []
        return [float(v) for v in (self.monte_carlo.speeds_kmh or self.pdf_speeds_kmh)]


Analysis = Annotated[Union[DeterministicAnalysis, StochasticAnalysis], Field(discriminator="kind")]
analysis_adapter: TypeAdapter[Analysis] = TypeAdapter(Analysis)


def parse_analysis(data: Any) -> DeterministicAnalysis | StochasticAnalysis:
    """Validate an analysis given as a dict or JSON string (errors name the field)."""
    if isinstance(data, (str, bytes)):
        return analysis_adapter.validate_json(data)
    return analysis_adapter.validate_python(data)


def _speed_index(speeds: Sequence[float], v: float) -> int | None:
    for i, s in enumerate(speeds):
        if abs(s - v) <= 1e-6:
            return i
    return None


# ============================================================================ resonance (eqs 17–18)
def _span_frequency_hz(span: Span) -> float:
    return bridge_frequency_hz(span.length, span.elastic_modulus * span.second_moment, span.mass_per_length)


def monitored_span(case: Case) -> int:
    """The span whose midspan histories are kept: the lowest f_b1 (eq. 17), the central one of ties.

    All samples of a study share it so that the PDEM transports one channel; with identical
    spans the central span is the one least affected by the ends of the modelled track.
    """
    f = np.array([_span_frequency_hz(b) for b in case.bridges])
    ties = np.flatnonzero(f <= f.min() * (1 + 1e-9))
    return int(ties[(len(ties) - 1) // 2])


def train_induced_resonance_kmh(case: Case, span: int | None = None) -> float:
    """Primary train-induced resonant speed v_br = f_b1 D_c (eqs 17–18) of one span [km/h]
    (default: the monitored span; D_c from :func:`solver.resonance.characteristic_interval`)."""
    b = case.bridges[monitored_span(case) if span is None else span]
    return _span_frequency_hz(b) * characteristic_interval(case) / KMH



def case_resonance_speeds(case: Case) -> list[dict[str, Any]]:
    """The case's resonance table for plots (paper Table 3; :func:`solver.resonance.resonance_speeds`),
    each row also under ``name`` (its label), the key the service's plots annotate with."""
    return [{"name": row["label"], **row} for row in resonance_speeds(case)]

# ============================================================================ point sets
def _rule(err: ValidationError) -> str:
    e = err.errors()[0]
    ctx = e.get("ctx") or {}
    ops = {"greater_than": ("gt", ">"), "greater_than_equal": ("ge", ">="), "less_than": ("lt", "<"),
           "less_than_equal": ("le", "<=")}
    if e["type"] in ops:
        key, op = ops[e["type"]]
        return f"{op} {ctx[key]}"
    if e["type"] == "finite_number":
        return "finite"
    return str(e["msg"])


def _check_points(case: Case, params: Sequence[RandomParameter], points: np.ndarray) -> None:
    """Refuse (never clip) points the case model rejects; refuse parameters that change the geometry.

    The case's field constraints are intervals, so each column's extremes decide.
    """
    base = geometry_signature(case)
    for j, p in enumerate(params):
        col = points[:, j]
        if not np.all(np.isfinite(col)):
            raise NonPhysicalParameterError(p.path, float(col[~np.isfinite(col)][0]), "finite")
        for value in (float(col.min()), float(col.max())):
            try:
                probe = case.with_values({p.path: value})
            except ValidationError as err:
                raise NonPhysicalParameterError(p.path, value, _rule(err)) from None
            if geometry_signature(probe) != base:
                raise ValueError(f"random_parameters[{j}].path = {p.path}: changes the geometry, mode counts or "
                                 "settings; only material parameters may be random")


def _freeze(ps: PointSet) -> PointSet:
    for a in (ps.points, ps.probabilities, ps.unit_points, ps.generator):
        if a is not None:
            a.setflags(write=False)
    return ps


def _means(case: Case, params: Sequence[RandomParameter]) -> list[float]:
    """Means of the parameters: their own, else the case value at the path (Table 1)."""
    return [p.resolve_mean(case.get_path(p.path)) for p in params]


@lru_cache(maxsize=16)
def _point_set_cached(case_json: str, analysis_json: str, monte_carlo: bool) -> PointSet:
    case = Case.model_validate_json(case_json)
    an = StochasticAnalysis.model_validate_json(analysis_json)
    params = an.random_parameters
    means = _means(case, params)
    if monte_carlo:
        ps = representative_point_set(params, an.monte_carlo.n_samples, "mc", an.monte_carlo.seed, means)
    else:
        ps = representative_point_set(params, an.n_points, an.method, an.seed, means,
                                      r0_squared=an.r0_squared if an.method == "glp" else None, lam=an.lam,
                                      rearrange=an.rearrange)
    _check_points(case, params, ps.points)
    return _freeze(ps)


def _stochastic(analysis: DeterministicAnalysis | StochasticAnalysis) -> StochasticAnalysis:
    if not isinstance(analysis, StochasticAnalysis):
        raise ValueError("a deterministic analysis has no random parameters or point set")
    return analysis


def point_set(case: Case, analysis: StochasticAnalysis) -> PointSet:
    """The representative points of the analysis (eqs 22–27), means from the case.

    Cached per process on (case, analysis); the arrays are read-only. Raises
    :class:`NonPhysicalParameterError` naming the parameter and value when a point is
    outside what the case model allows (e.g. a negative stiffness).
    """
    an = _stochastic(analysis)
    return _point_set_cached(case.canonical_json(), an.model_dump_json(), False)


def monte_carlo_point_set(case: Case, analysis: StochasticAnalysis) -> PointSet:
    """The seeded plain Monte Carlo samples of ``analysis.monte_carlo`` (equal probabilities)."""
    an = _stochastic(analysis)
    if an.monte_carlo is None:
        raise ValueError("monte_carlo: the analysis requests no Monte Carlo samples")
    return _point_set_cached(case.canonical_json(), an.model_dump_json(), True)


def mean_case(case: Case, analysis: DeterministicAnalysis | StochasticAnalysis) -> Case:
    """The case at the mean parameters (the paper's "deterministic analysis")."""
    if isinstance(analysis, DeterministicAnalysis):
        return case
    params = analysis.random_parameters
    return case.with_values({p.path: m for p, m in zip(params, _means(case, params), strict=True)})


def sample_cases(case: Case, analysis: DeterministicAnalysis | StochasticAnalysis, indices: Sequence[int], *,
                 kind: Literal["points", "monte_carlo"] = "points") -> list[Case]:
    """Validated cases of the given point indices (``-1`` = mean parameters)."""
    out = []
    ps = None
    for q in indices:
        if q == MEAN_POINT:
            out.append(mean_case(case, analysis))
            continue
        if ps is None:
            ps = monte_carlo_point_set(case, analysis) if kind == "monte_carlo" else point_set(case, analysis)
        if not 0 <= q < ps.points.shape[0]:
            raise IndexError(f"point {q} is outside the point set of {ps.points.shape[0]} points")
        out.append(case.with_values({p.path: float(v) for p, v in zip(analysis.random_parameters, ps.points[q])}))
    return out


# ============================================================================ plan
@dataclass
class Chunk:
    """One unit of work: a batch of points at one speed (one ``simulate_batch`` call)."""

    index: int
    kind: ChunkKind
    speed_kmh: float | None
    points: list[int]

    def to_dict(self) -> dict[str, Any]:
        return {"index": self.index, "kind": self.kind, "speed_kmh": self.speed_kmh, "points": list(self.points)}

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Chunk":
        if d.get("kind") not in ("deterministic", "points", "monte_carlo", "resonance"):
            raise ValueError(f"kind: unknown chunk kind {d.get('kind')!r}")
        speed = d.get("speed_kmh")
        return cls(int(d["index"]), d["kind"], None if speed is None else float(speed), [int(q) for q in d["points"]])


def _blocks(n: int, size: int) -> list[list[int]]:
    return [list(range(i, min(i + size, n))) for i in range(0, n, size)]


def _check_case(case: Case, analysis: StochasticAnalysis) -> None:
    has_cars = any(isinstance(v, TenDofVehicle) for v in case.train.vehicles)
    if "carbody_acceleration" in analysis.responses and not has_cars:
        raise ValueError("responses: carbody_acceleration needs 10-DOF cars in the train")


def resonance_points(case: Case, analysis: StochasticAnalysis) -> list[tuple[int, float]]:
    """(point, v_br [km/h]) of the mean parameters (-1) and of every point (eqs 17–18)."""
    span = monitored_span(case)
    cases = sample_cases(case, analysis, [MEAN_POINT, *range(point_set(case, analysis).points.shape[0])])
    return [(q, train_induced_resonance_kmh(c, span)) for q, c in zip([MEAN_POINT, *range(len(cases) - 1)], cases)]


def _resonance_speed(v_kmh: float) -> float:
    return round(round(v_kmh / RESONANCE_SPEED_ROUNDING_KMH) * RESONANCE_SPEED_ROUNDING_KMH, 9)


def plan(case: Case, analysis: DeterministicAnalysis | StochasticAnalysis) -> list[Chunk]:
    """All chunks of the analysis, indexed 0… in a fixed order.

    Deterministic: one chunk per speed. Stochastic: per speed, the mean-parameter chunk
    (Tables 4/5 "deterministic analysis") and blocks of ``block_size`` points; then the
    random-resonance chunks (each point at its own v_br, points whose v_br rounds to the
    same 0.1 km/h share one); then the Monte Carlo blocks.
    """
    chunks: list[Chunk] = []

    def add(kind: ChunkKind, speed: float, points: list[int]) -> None:
        chunks.append(Chunk(len(chunks), kind, speed, points))

    if isinstance(analysis, DeterministicAnalysis):
        for v in analysis.speeds():
            add("deterministic", v, [MEAN_POINT])
        return chunks
    _check_case(case, analysis)
    n = point_set(case, analysis).points.shape[0]
    for v in analysis.speeds():
        add("deterministic", v, [MEAN_POINT])
        for block in _blocks(n, analysis.block_size):
            add("points", v, block)
    if analysis.random_resonance:
        groups: dict[float, list[int]] = {}
        for q, v_br in resonance_points(case, analysis):
            groups.setdefault(_resonance_speed(v_br), []).append(q)
        for v in sorted(groups):
            for block in _blocks(len(groups[v]), analysis.block_size):
                add("resonance", v, [groups[v][i] for i in block])
    if analysis.monte_carlo is not None:
        n_mc = monte_carlo_point_set(case, analysis).points.shape[0]
        for v in analysis.monte_carlo_speeds():
            for block in _blocks(n_mc, analysis.block_size):
                add("monte_carlo", v, block)
    return chunks


# ============================================================================ samples
def _encode(a: np.ndarray, arrays: str) -> Any:
    if arrays == "list":
        return a.tolist()
    return {"dtype": a.dtype.str, "shape": list(a.shape), "data": base64.b64encode(a.tobytes()).decode()}


def _decode(v: Any) -> np.ndarray:
    if isinstance(v, dict):
        return np.frombuffer(base64.b64decode(v["data"]), dtype=np.dtype(v["dtype"])).reshape(v["shape"]).copy()
    return np.asarray(v, dtype=float)


@dataclass
class Sample:
    """One passage of one point at one speed; failed samples carry the reason and no numbers.

    ``histories``: ``t`` [s], ``bridge_displacement`` [m], ``bridge_acceleration`` and
    ``bridge_acceleration_filtered`` [m/s²] at midspan of the monitored span
    (``extras["span"]``), ``carbody_acceleration_first`` / ``_last`` [m/s², eq. 32];
    stride-decimated to at most ``MAX_HISTORY_POINTS`` (Monte Carlo samples keep none).
    """

    chunk: int
    point: int
    speed_kmh: float
    kind: str
    status: Literal["ok", "failed"]
    error: str | None = None
    maxima: dict[str, float] = field(default_factory=dict)
    histories: dict[str, np.ndarray] = field(default_factory=dict)
    extras: dict[str, Any] = field(default_factory=dict)

    def to_dict(self, arrays: Literal["list", "base64", "omit"] = "list") -> dict[str, Any]:
        """JSON-ready dict; ``arrays``: histories as lists, as base64 of the raw bytes, or left out."""
        d: dict[str, Any] = {"chunk": self.chunk, "point": self.point, "speed_kmh": self.speed_kmh, "kind": self.kind,
                             "status": self.status, "error": self.error, "maxima": dict(self.maxima),
                             "extras": self.extras}
        if arrays != "omit":
            d["histories"] = {k: _encode(v, arrays) for k, v in self.histories.items()}
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "Sample":
        if d.get("status") not in ("ok", "failed"):
            raise ValueError(f"status: must be 'ok' or 'failed', got {d.get('status')!r}")
        return cls(int(d["chunk"]), int(d["point"]), float(d["speed_kmh"]), str(d["kind"]), d["status"],
                   d.get("error"), {k: float(v) for k, v in d.get("maxima", {}).items()},
                   {k: _decode(v) for k, v in d.get("histories", {}).items()}, dict(d.get("extras", {})))


def _histories(resp: Response, span: int) -> tuple[dict[str, np.ndarray], int]:
    filtered = resp.bridge_midspan_acceleration_filtered
    rows = {"t": resp.t, "bridge_displacement": resp.bridge_midspan_displacement[span],
            "bridge_acceleration": resp.bridge_midspan_acceleration[span], "bridge_acceleration_filtered": filtered[span]}
    if resp.carbody_acceleration.shape[0]:
        rows["carbody_acceleration_first"] = resp.carbody_acceleration[0]
        rows["carbody_acceleration_last"] = resp.carbody_acceleration[-1]
    factor = max(1, -(-resp.t.size // MAX_HISTORY_POINTS))
    return {k: np.ascontiguousarray(v[::factor], dtype=float) for k, v in rows.items()}, factor


def _ok_sample(chunk: Chunk, q: int, resp: Response, span: int, extras: dict[str, Any]) -> Sample:
    maxima = {k: float(v) for k, v in resp.maxima().items() if k != "speed_kmh"}
    hist, factor = ({}, 1) if chunk.kind == "monte_carlo" else _histories(resp, span)
    ex = {"span": span, "dt": resp.dt, "n_steps": resp.n_steps, "max_stable_dt": resp.max_stable_dt,
          "history_decimation": factor, "code_checks": resp.code_checks(), "provenance": dict(resp.provenance), **extras}
    return Sample(chunk.index, q, float(chunk.speed_kmh), chunk.kind, "ok", None, maxima, hist, ex)


def run_chunk(case: Case, analysis: DeterministicAnalysis | StochasticAnalysis, chunk: Chunk, *,
              should_stop: Callable[[], bool] | None = None,
              progress: Callable[[int, int], None] | None = None) -> list[Sample]:
    """Run one chunk: one ``simulate_batch`` call; on a blow-up or an unstable time step the
    batch is retried sample by sample so that only the failing samples are ``failed``.

    ``should_stop()`` is checked before the batch, between retried samples and (through
    ``simulate_batch``) between integration blocks: it raises ``solver.Cancelled``.
    ``progress(done, total)`` counts integration steps of the chunk.
    """
    if chunk.speed_kmh is None:
        raise ValueError(f"chunk {chunk.index}: speed_kmh is required")
    cases = sample_cases(case, analysis, chunk.points, kind="monte_carlo" if chunk.kind == "monte_carlo" else "points")
    span = monitored_span(case)
    v_br: dict[int, float] = {}
    if chunk.kind == "resonance":
        v_br = {q: train_induced_resonance_kmh(c, span) for q, c in zip(chunk.points, cases)}
    step_stop = None if should_stop is None else (lambda _step: should_stop())

    def stop_now() -> None:
        if should_stop is not None and should_stop():
            raise Cancelled(f"chunk {chunk.index} cancelled")

    def extras(q: int) -> dict[str, Any]:
        return {"v_br_kmh": v_br[q]} if q in v_br else {}

    stop_now()
    try:
        responses = simulate_batch(cases, chunk.speed_kmh, should_stop=step_stop, progress=progress)
        return [_ok_sample(chunk, q, r, span, extras(q)) for q, r in zip(chunk.points, responses)]
    except (BlowUpError, StabilityError) as err:
        if len(cases) == 1:
            return [Sample(chunk.index, chunk.points[0], float(chunk.speed_kmh), chunk.kind, "failed",
                           f"{type(err).__name__}: {err}", extras=extras(chunk.points[0]))]
    samples = []
    for i, (q, c) in enumerate(zip(chunk.points, cases)):
        stop_now()
        sub = None if progress is None else (lambda n, total, i=i: progress(i * total + n, len(cases) * total))
        try:
            resp = simulate_batch([c], chunk.speed_kmh, should_stop=step_stop, progress=sub)[0]
            samples.append(_ok_sample(chunk, q, resp, span, extras(q)))
        except (BlowUpError, StabilityError) as err:
            samples.append(Sample(chunk.index, q, float(chunk.speed_kmh), chunk.kind, "failed",
                                  f"{type(err).__name__}: {err}", extras=extras(q)))
    return samples


# ============================================================================ reduce
def _json(x: Any) -> Any:
    """Plain floats / ints / lists / dicts; non-finite numbers become None."""
    if isinstance(x, dict):
        return {str(k): _json(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json(v) for v in x]
    if isinstance(x, np.ndarray):
        return _json(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        return float(x) if math.isfinite(x) else None
    return x


def _index_samples(chunks: list[Chunk], samples: Sequence[Sample]) -> dict[tuple[int, int], Sample]:
    """Samples by (chunk, point), checked against the plan: nothing missing, extra or repeated."""
    by_key: dict[tuple[int, int], Sample] = {}
    for s in samples:
        if not 0 <= s.chunk < len(chunks) or s.point not in chunks[s.chunk].points or s.kind != chunks[s.chunk].kind:
            raise ValueError(f"sample (chunk {s.chunk}, point {s.point}, kind {s.kind}) is not part of the plan")
        if (s.chunk, s.point) in by_key:
            raise ValueError(f"sample (chunk {s.chunk}, point {s.point}) is given twice")
        by_key[(s.chunk, s.point)] = s
    missing = [(c.index, q) for c in chunks for q in c.points if (c.index, q) not in by_key]
    if missing:
        raise ValueError(f"{len(missing)} samples of the plan are missing, e.g. (chunk, point) = {missing[:5]}")
    return by_key


def _failures(samples: Sequence[Sample], max_failed_fraction: float) -> dict[str, Any]:
    failed = [s for s in samples if s.status == "failed"]
    frac = len(failed) / max(len(samples), 1)
    if frac > max_failed_fraction:
        raise ValueError(f"{len(failed)} of {len(samples)} samples failed ({100 * frac:.1f} % > max_failed_fraction "
                         f"{100 * max_failed_fraction:.1f} %); first failure: {failed[0].error}")
    return {"total": len(samples), "failed": len(failed), "failed_fraction": frac,
            "failures": [{"chunk": s.chunk, "point": s.point, "speed_kmh": s.speed_kmh, "kind": s.kind,
                          "error": s.error} for s in failed]}


def _reduce_deterministic(case: Case, analysis: DeterministicAnalysis, samples: Sequence[Sample]) -> dict[str, Any]:
    chunks = plan(case, analysis)
    by_key = _index_samples(chunks, samples)
    failures = _failures(samples, 1.0)
    rows = []
    for c in chunks:
        s = by_key[(c.index, MEAN_POINT)]
        rows.append({"speed_kmh": c.speed_kmh, "status": s.status, "error": s.error, **s.maxima})
    return {"kind": "deterministic", "case_hash": case.hash(), "monitored_span": monitored_span(case),
            "speeds_kmh": analysis.speeds(), "rows": rows, "resonance_speeds": case_resonance_speeds(case),
            "samples": failures}


@dataclass
class _Group:
    """The ok points of one speed (or of the resonance / Monte Carlo runs) with renormalized P_q."""

    points: list[int]
    samples: list[Sample]
    probabilities: np.ndarray
    failed_probability: float

    def maxima(self, key: str) -> np.ndarray:
        return np.array([s.maxima[key] for s in self.samples])


def _group(samples: list[Sample], probabilities: np.ndarray) -> _Group:
    ok = [s for s in samples if s.status == "ok"]
    p_all = np.array([probabilities[s.point] for s in samples])
    p_ok = np.array([probabilities[s.point] for s in ok])
    total = p_ok.sum()
    if not ok or total <= 0:
        raise ValueError(f"no successful sample with positive probability among {len(samples)} samples "
                         f"(kind {samples[0].kind}, speed {samples[0].speed_kmh} km/h)")
    return _Group([s.point for s in ok], ok, p_ok / total, float(1.0 - total / p_all.sum()))


def _table_row(speed: float, g: _Group, info: ResponseInfo, det: Sample) -> dict[str, Any]:
    w = g.maxima(info.maximum)
    m = weighted_moments(w, g.probabilities)
    det_value = det.maxima.get(info.maximum) if det.status == "ok" else None
    upper = float(m.upper)
    return {"speed_kmh": speed, "mean": float(m.mean), "std": float(m.std), "mean_minus_3std": float(m.lower),
            "mean_plus_3std": upper, "min": float(w.min()), "max": float(w.max()), "deterministic": det_value,
            "deviation_percent": None if not det_value else (upper - det_value) / det_value * 100.0,
            "n_points": len(g.samples), "failed_probability": g.failed_probability}


def _pdf(analysis: StochasticAnalysis, g: _Group, det: Sample, info: ResponseInfo) -> dict[str, Any]:
    """PDEM density of one history (eqs 29–31) on ``pdf_times`` × ``pdf_cells`` after ``pdf_skip_s``.

    The GDEE is integrated between the output times only: each packet moves by its history's
    increments (secant velocity), so the density at an output time is that of the point
    values there, spread by the TVD scheme; the initial condition is those values at the
    first output time.
    """
    t = g.samples[0].histories["t"]
    for s in g.samples[1:]:
        if not np.array_equal(s.histories["t"], t):
            raise ValueError(f"samples at {s.speed_kmh} km/h have different time axes")
    i0 = int(np.searchsorted(t, analysis.pdf_skip_s - 1e-12))
    if t.size - i0 < 3:
        raise ValueError(f"pdf_skip_s = {analysis.pdf_skip_s} s leaves {t.size - i0} history samples of the "
                         f"{t[-1]:.3g} s passage at {g.samples[0].speed_kmh} km/h (need >= 3)")
    idx = np.unique(np.linspace(i0, t.size - 1, min(analysis.pdf_times, t.size - i0)).round().astype(int))
    x = np.stack([s.histories[info.history][idx] for s in g.samples])
    lo, hi = float(x.min()), float(x.max())
    pad = 0.05 * (hi - lo) if hi > lo else max(abs(hi), 1e-12)
    grid = np.linspace(lo - pad, hi + pad, analysis.pdf_cells)
    density = pdem_density(t[idx], x, g.probabilities, grid)
    stats = pdem_statistics(grid, density)
    m = weighted_moments(x, g.probabilities)
    det_curve = det.histories[info.history][idx] if det.status == "ok" else None
    return {"unit": info.unit, "history": info.history, "t": t[idx], "x": grid, "density": density,
            "mass": stats.mass, "pdem_mean": stats.mean, "pdem_std": stats.std,
            "mean": m.mean, "std": m.std, "lower": m.lower, "upper": m.upper, "deterministic": det_curve}


def _extreme(w: np.ndarray, prob: np.ndarray, w_max: float, cells: int) -> dict[str, Any]:
    grid = np.linspace(0.0, w_max, cells + 1)
    pdf, cdf = extreme_value_distribution(w, prob, grid)
    return {"w": grid, "pdf": pdf, "cdf": cdf}


def _exceedances(g: _Group) -> dict[str, float]:
    """EN 1990 A2 exceedance probabilities: filtered deck acceleration and car-body acceleration maxima."""
    kw = {}
    if "bridge_acceleration_filtered_max" in g.samples[0].maxima:
        kw["deck_acceleration"] = g.maxima("bridge_acceleration_filtered_max")
    if "carbody_acceleration_max" in g.samples[0].maxima:
        kw["carbody_acceleration"] = g.maxima("carbody_acceleration_max")
    return code_limit_exceedances(g.probabilities, **kw)


def _ks_distance(mc: np.ndarray, grid: np.ndarray, cdf: np.ndarray) -> float:
    """Kolmogorov–Smirnov distance between the MC empirical CDF and a CDF given on a grid."""
    w = np.sort(mc)
    f = np.interp(w, grid, cdf)
    i = np.arange(1, w.size + 1)
    return float(max(np.max(i / w.size - f), np.max(f - (i - 1) / w.size)))


def describe_point_set(case: Case, analysis: StochasticAnalysis, ps: PointSet) -> dict[str, Any]:
    """The point set as JSON: generator, discrepancies, points and probabilities."""
    params = analysis.random_parameters
    means = _means(case, params)
    return {
        "n_points": int(ps.points.shape[0]), "method": ps.method, "seed": analysis.seed,
        "r0_squared": analysis.r0_squared if ps.method == "glp" else None, "lam": analysis.lam,
        "lattice_n": ps.lattice_n, "generator": ps.generator, "lattice_criterion": ps.lattice_criterion,
        "lattice_discrepancy": ps.lattice_discrepancy, "n_inside_sphere": ps.n_inside_sphere,
        "gf_discrepancy": ps.gf_discrepancy, "probability_sum": float(ps.probabilities.sum()),
        "parameters": [{"path": p.path, "distribution": p.distribution, "mean": m, "cov": p.cov,
                        "std": p.std(m), "lower": p.lower, "upper": p.upper} for p, m in zip(params, means)],
        "points": ps.points, "probabilities": ps.probabilities,
    }


def _reduce_stochastic(case: Case, analysis: StochasticAnalysis, samples: Sequence[Sample]) -> dict[str, Any]:
    chunks = plan(case, analysis)
    by_key = _index_samples(chunks, samples)
    failures = _failures(samples, analysis.max_failed_fraction)
    ps = point_set(case, analysis)
    infos = {r: RESPONSES[r] for r in analysis.responses}
    speeds = analysis.speeds()
    det: dict[float, Sample] = {}
    at_speed: dict[float, list[Sample]] = {v: [] for v in speeds}
    resonance: list[Sample] = []
    mc_at: dict[float, list[Sample]] = {}
    for c in chunks:
        group = [by_key[(c.index, q)] for q in c.points]
        if c.kind == "deterministic":
            det[c.speed_kmh] = group[0]
        elif c.kind == "points":
            at_speed[c.speed_kmh].extend(group)
        elif c.kind == "resonance":
            resonance.extend(group)
        else:
            mc_at.setdefault(c.speed_kmh, []).extend(group)
    groups = {v: _group(at_speed[v], ps.probabilities) for v in speeds}

    tables = {r: [_table_row(v, groups[v], info, det[v]) for v in speeds] for r, info in infos.items()}
    pdfs = [{"speed_kmh": v, "responses": {r: _pdf(analysis, groups[v], det[v], info) for r, info in infos.items()}}
            for v in analysis.pdf_speeds_kmh]
    extremes = []
    for v in speeds:
        g = groups[v]
        resp = {}
        for r, info in infos.items():
            w = g.maxima(info.maximum)
            resp[r] = _extreme(w, g.probabilities, 1.2 * float(w.max()) or 1.0, analysis.pdf_cells)
        extremes.append({"speed_kmh": v, "responses": resp,
                         "exceedance": _exceedances(g)})

    out: dict[str, Any] = {
        "kind": "stochastic", "case_hash": case.hash(), "monitored_span": monitored_span(case), "speeds_kmh": speeds,
        "responses": {r: {"maximum": i.maximum, "history": i.history, "unit": i.unit} for r, i in infos.items()},
        "code_limits": {k: {"response": resp, "limit": lim} for k, (resp, lim) in CODE_LIMITS.items()},
        "point_set": describe_point_set(case, analysis, ps), "tables": tables, "pdf": pdfs,
        "extreme_values": extremes, "random_resonance": None, "screening": None, "monte_carlo": None,
        "resonance_speeds": case_resonance_speeds(mean_case(case, analysis)), "samples": failures,
    }
    if analysis.random_resonance:
        out["random_resonance"], out["screening"] = _reduce_resonance(case, analysis, ps, resonance, infos)
    if analysis.monte_carlo is not None:
        out["monte_carlo"] = _reduce_monte_carlo(analysis, groups, mc_at, infos)
    return _json(out)


def _reduce_resonance(case: Case, analysis: StochasticAnalysis, ps: PointSet, samples: list[Sample],
                      infos: dict[str, ResponseInfo]) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """Random resonance (Figs 12–13) and the screening of Fig. 14."""
    det = next(s for s in samples if s.point == MEAN_POINT)
    pts = [s for s in samples if s.point != MEAN_POINT]
    g = _group(pts, ps.probabilities)
    v = np.array([s.extras["v_br_kmh"] for s in pts])  # known from the parameters, failed passages included
    p = ps.probabilities[[s.point for s in pts]]
    m = weighted_moments(v, p / p.sum())
    rows = [{"point": s.point, "v_br_kmh": s.extras["v_br_kmh"], "speed_kmh": s.speed_kmh,
             "probability": float(ps.probabilities[s.point]), "status": s.status, "error": s.error,
             "maxima": {r: s.maxima.get(i.maximum) for r, i in infos.items()}} for s in pts]
    det_max = {r: det.maxima.get(i.maximum) for r, i in infos.items()} if det.status == "ok" else None
    result = {"v_br_min_kmh": float(v.min()), "v_br_max_kmh": float(v.max()), "v_br_mean_kmh": float(m.mean),
              "v_br_std_kmh": float(m.std), "deterministic": {"v_br_kmh": det.extras["v_br_kmh"], "status": det.status,
                                                             "error": det.error, "maxima": det_max},
              "points": rows, "failed_probability": g.failed_probability}
    if analysis.screening is None:
        return result, None
    sc = analysis.screening
    if det_max is None or any(not det_max[r] for r in infos):
        raise ValueError("screening: the mean-parameter resonance passage failed or has zero responses (R_det)")
    means = np.array(_means(case, analysis.random_parameters))
    chosen = []
    for s in g.samples:
        ratios = {r: s.maxima[i.maximum] / det_max[r] for r, i in infos.items()}
        if s.extras["v_br_kmh"] > sc.v0_kmh and all(x <= sc.alpha for x in ratios.values()):
            chosen.append({"point": s.point, "v_br_kmh": s.extras["v_br_kmh"], "ratios": ratios,
                           "normalized_parameters": dict(zip([p.path for p in analysis.random_parameters],
                                                             ps.points[s.point] / means))})
    return result, {"v0_kmh": sc.v0_kmh, "alpha": sc.alpha, "responses": list(infos), "n_selected": len(chosen),
                    "points": chosen}


def _reduce_monte_carlo(analysis: StochasticAnalysis, groups: dict[float, _Group], mc_at: dict[float, list[Sample]],
                        infos: dict[str, ResponseInfo]) -> dict[str, Any]:
    """Moments and extreme-value CDFs of plain MC against the PDEM at the same speeds."""
    out = []
    for v, mc_samples in mc_at.items():
        mc = [s for s in mc_samples if s.status == "ok"]
        if not mc:
            raise ValueError(f"monte_carlo: every sample at {v} km/h failed")
        g = groups[v]
        resp = {}
        for r, info in infos.items():
            w_mc = np.array([s.maxima[info.maximum] for s in mc])
            w_pd = g.maxima(info.maximum)
            pd = weighted_moments(w_pd, g.probabilities)
            ev = _extreme(w_pd, g.probabilities, 1.2 * float(max(w_pd.max(), w_mc.max())) or 1.0, analysis.pdf_cells)
            resp[r] = {"mc_mean": float(w_mc.mean()), "mc_std": float(w_mc.std()), "pdem_mean": float(pd.mean),
                       "pdem_std": float(pd.std), "w": ev["w"], "pdem_cdf": ev["cdf"],
                       "mc_cdf": np.searchsorted(np.sort(w_mc), ev["w"], side="right") / w_mc.size,
                       "ks_distance": _ks_distance(w_mc, ev["w"], ev["cdf"])}
        out.append({"speed_kmh": v, "n_samples": len(mc_samples), "n_failed": len(mc_samples) - len(mc),
                    "responses": resp})
    return {"seed": analysis.monte_carlo.seed, "speeds": out}


def reduce(case: Case, analysis: DeterministicAnalysis | StochasticAnalysis, samples: Sequence[Sample]) -> dict[str, Any]:
    """Combine the samples of every chunk of ``plan(case, analysis)`` into JSON-ready results.

    Raises ``ValueError`` when samples are missing, foreign or repeated, or when more than
    ``max_failed_fraction`` of them failed. Statistics use the probabilities of the
    successful points, renormalized (``failed_probability`` reports what was dropped).
    """
    if isinstance(analysis, DeterministicAnalysis):
        return _json(_reduce_deterministic(case, analysis, samples))
    return _reduce_stochastic(case, analysis, samples)


__all__ = [
    "MAX_SPEED_KMH", "MEAN_POINT", "RESPONSES", "Analysis", "Chunk", "DeterministicAnalysis", "MonteCarloSettings",
    "Sample", "ScreeningSettings", "SpeedRange", "StochasticAnalysis", "analysis_adapter", "case_resonance_speeds",
    "describe_point_set", "mean_case", "monitored_span",
    "monte_carlo_point_set", "parse_analysis", "plan", "point_set", "reduce", "resonance_points", "run_chunk",
    "sample_cases", "train_induced_resonance_kmh",
]
