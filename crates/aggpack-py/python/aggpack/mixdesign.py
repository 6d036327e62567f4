"""Mix design: Superpave volumetrics, compaction-curve analysis, the filler/binder design loop, OLS/ANOVA,
Box-Cox, the seeded SOM."""

from aggpack._native import (
    box_cox,
    box_cox_search,
    compaction,
    design_first_estimate,
    ols,
    som,
    volumetrics,
)
from aggpack._native import design_loop_run as design_loop

__all__ = [
    "box_cox",
    "box_cox_search",
    "compaction",
    "design_first_estimate",
    "design_loop",
    "ols",
    "som",
    "volumetrics",
]
