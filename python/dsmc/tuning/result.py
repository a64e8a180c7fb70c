"""What ``dsmc.tune`` returns: every evaluation, the best configuration, its cost and a report."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dsmc.tuning.space import AnyController, Space

__all__ = ["Evaluation", "TuneResult", "pareto_front"]


@dataclass(frozen=True)
class Evaluation:
    """One candidate: its values, its cost and the summary of its runs."""

    #: Position in the history (0 is the start).
    index: int
    #: CMA-ES generation (0 for the start).
    generation: int
    values: dict[str, float]
    cost: float
    #: The error quantile of the cost (or 90 %), rad for the pendulum; inf if too many runs stopped.
    error: float
    #: Median total variation of u over the completed runs.
    total_variation_u: float
    #: 90th percentile of the same.
    total_variation_u_p90: float
    #: Share of the runs that reached the horizon.
    completed: float

    def as_dict(self) -> dict[str, Any]:
        """JSON-ready (infinities stay floats; ``dsmc.studies.common.write_json`` makes them null)."""
        return {
            "index": self.index,
            "generation": self.generation,
            "values": dict(self.values),
            "cost": self.cost,
            "error": self.error,
            "total_variation_u": self.total_variation_u,
            "total_variation_u_p90": self.total_variation_u_p90,
            "completed": self.completed,
        }


def pareto_front(evaluations: tuple[Evaluation, ...] | list[Evaluation]) -> list[Evaluation]:
    """The evaluations no other beats on both the error quantile and the median TV(u) (finite
    ones only), by increasing error."""
    finite = sorted(
        (e for e in evaluations if math.isfinite(e.error) and math.isfinite(e.total_variation_u)),
        key=lambda e: (e.error, e.total_variation_u),
    )
    front: list[Evaluation] = []
    for e in finite:
        if not front or e.total_variation_u < front[-1].total_variation_u:
            front.append(e)
    return front


@dataclass(frozen=True)
class TuneResult:
    """A finished search."""

    space: Space
    #: Every evaluation in order, the start first.
    history: tuple[Evaluation, ...]
    #: The cost as used (a RobustCost with its scales filled in, or the user's callable).
    cost_function: Any
    seed: int
    budget: int
    popsize: int
    #: Wall time of the search, s.
    seconds: float
    #: Runs per candidate (plants x references x initial states).
    runs_per_candidate: int
    #: Why the search ended: "budget", or the CMA-ES termination criteria that ended it sooner.
    stopped: str = "budget"

    @property
    def best_evaluation(self) -> Evaluation:
        """The evaluation of lowest cost (the earliest among equals)."""
        return min(self.history, key=lambda e: (e.cost, e.index))

    @property
    def best(self) -> dict[str, float]:
        """The best values of the searched parameters."""
        return dict(self.best_evaluation.values)

    @property
    def cost(self) -> float:
        """The best cost."""
        return self.best_evaluation.cost

    @property
    def start(self) -> Evaluation:
        """The evaluation of the start."""
        return self.history[0]

    @property
    def evaluations(self) -> int:
        """How many candidates were evaluated."""
        return len(self.history)

    @property
    def keywords(self) -> dict[str, Any]:
        """Every keyword of the best controller (fixed and searched), as its constructor takes
        them (for "paper", the Gains fields among them)."""
        return {**self.space.fixed, **self.best}

    def controller(self) -> AnyController:
        """A fresh controller with the best configuration (call again for another)."""
        return self.space.build(self.best)

    def pareto(self) -> list[Evaluation]:
        """The Pareto front of the history: error quantile against median TV(u)."""
        return pareto_front(self.history)

    def costs(self) -> np.ndarray:
        """The cost of every evaluation, in order."""
        return np.array([e.cost for e in self.history])

    def as_dict(self) -> dict[str, Any]:
        """The search as a JSON-ready dict: space, cost, seed, budget, best, start, the Pareto
        front and the whole history."""
        return {
            "space": self.space.as_dict(),
            "cost": self._cost_text(),
            "seed": self.seed,
            "budget": self.budget,
            "popsize": self.popsize,
            "evaluations": self.evaluations,
            "runs_per_candidate": self.runs_per_candidate,
            "seconds": self.seconds,
            "stopped": self.stopped,
            "best": self.best_evaluation.as_dict(),
            "keywords": self.keywords,
            "start": self.start.as_dict(),
            "pareto_front": [e.as_dict() for e in self.pareto()],
            "history": [e.as_dict() for e in self.history],
        }

    def report(self) -> str:
        """A few lines: the search, the start against the best, the best values."""
        best, start = self.best_evaluation, self.start

        def line(name: str, e: Evaluation) -> str:
            return (f"  {name:<6} cost {e.cost:.4g}, error quantile {e.error:.3g}, median TV(u) "
                    f"{e.total_variation_u:.4g}, completed {e.completed:.0%}")

        lines = [
            f"tune {self.space.kind}: {self.evaluations} evaluations of {self.runs_per_candidate} runs "
            f"(CMA-ES, population {self.popsize}, seed {self.seed}) in {self.seconds:.1f} s"
            + ("" if self.stopped == "budget" else f"; {self.stopped}"),
            f"  cost: {self._cost_text()}",
            line("start", start),
            line("best", best) + f" (evaluation {best.index})",
            "  best values: " + ", ".join(f"{k} {v:.4g}" for k, v in best.values.items()),
        ]
        if self.space.fixed:
            lines.append("  fixed: " + ", ".join(f"{k} {v!r}" for k, v in self.space.fixed.items()))
        return "\n".join(lines)

    def _cost_text(self) -> str:
        describe = getattr(self.cost_function, "describe", None)
        return describe() if callable(describe) else repr(self.cost_function)

    def __repr__(self) -> str:
        return f"TuneResult({self.space.kind}, {self.evaluations} evaluations, best cost {self.cost:.4g})"
