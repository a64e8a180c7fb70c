"""The parts of ``dsmc.tune``: the search spaces (``Space``, ``Parameter``, ``space``), the default
cost (``RobustCost``), the result (``TuneResult``, ``Evaluation``, ``pareto_front``) and the
progress bar (``TuneProgress``). ``dsmc.tune`` itself lives in ``dsmc/tune.py``."""

from dsmc.tuning.cost import FAILED, RobustCost, error_quantile, summarize
from dsmc.tuning.progress import TuneProgress
from dsmc.tuning.result import Evaluation, TuneResult, pareto_front
from dsmc.tuning.space import KINDS, AnyController, Parameter, Space, space

__all__ = [
    "FAILED",
    "KINDS",
    "AnyController",
    "Evaluation",
    "Parameter",
    "RobustCost",
    "Space",
    "TuneProgress",
    "TuneResult",
    "error_quantile",
    "pareto_front",
    "space",
    "summarize",
]
