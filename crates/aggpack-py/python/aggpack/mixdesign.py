"""Mix design: Superpave volumetrics, compaction-curve analysis, OLS/ANOVA, Box-Cox, the seeded SOM."""

from aggpack._native import box_cox, box_cox_search, compaction, ols, som, volumetrics

__all__ = ["box_cox", "box_cox_search", "compaction", "ols", "som", "volumetrics"]
