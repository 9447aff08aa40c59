"""All models on the same wheel torques, and their pairwise errors: the contact model, the
reduced model's forms and the rigid finite-roller model. The models run by name
(:mod:`~mecanum_mj.comparison.models`), the comparison (:mod:`~mecanum_mj.comparison.comparison`),
its metrics (:mod:`~mecanum_mj.comparison.metrics`), the energy books of its summary
(:mod:`~mecanum_mj.comparison.energy_summary`) and the Table 2 direction check
(:mod:`~mecanum_mj.comparison.directions`)."""

from mecanum_mj.comparison.comparison import (
    BUDGET_STEPS,
    DEFAULT_FORMS,
    RECORD_DT,
    REDUCED_DT,
    Comparison,
    ComparisonSoFar,
    TrackScores,
    compare,
    finite_roller_errors,
    score_tracks,
    vs_finite_rollers,
)
from mecanum_mj.comparison.directions import DirectionCheck, direction_check
from mecanum_mj.comparison.energy_summary import (
    contact_energy,
    energy_entry,
    energy_summary,
    finite_roller_energy,
)
from mecanum_mj.comparison.metrics import (
    FormMetrics,
    flat_metrics,
    form_metrics,
    metric_names,
    metrics_against,
    motions,
)
from mecanum_mj.comparison.models import (
    FINITE_ROLLERS,
    MODEL_NAMES,
    ModelRuns,
    check_models,
    finite_roller_run,
    finite_roller_runs,
    model_tracks,
    reduced_tracks,
)

__all__ = [
    "BUDGET_STEPS",
    "DEFAULT_FORMS",
    "FINITE_ROLLERS",
    "MODEL_NAMES",
    "RECORD_DT",
    "REDUCED_DT",
    "Comparison",
    "ComparisonSoFar",
    "DirectionCheck",
    "FormMetrics",
    "ModelRuns",
    "TrackScores",
    "check_models",
    "compare",
    "contact_energy",
    "direction_check",
    "energy_entry",
    "energy_summary",
    "finite_roller_energy",
    "finite_roller_errors",
    "finite_roller_run",
    "finite_roller_runs",
    "flat_metrics",
    "form_metrics",
    "metric_names",
    "metrics_against",
    "model_tracks",
    "motions",
    "reduced_tracks",
    "score_tracks",
    "vs_finite_rollers",
]
