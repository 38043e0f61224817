"""Experiments (layer 4): designs of alternatives x weather outcomes sailed as batches, payoffs, sweeps, the case study.

One noun per module:

* :mod:`~layline.experiment.schema`: the experiment file (TOML) — its schema, field paths into a
  scenario, validation, loading, the hash and the payload a worker rebuilds it from;
* :mod:`~layline.experiment.design`: the runs of the design (factors, alternatives, outcomes,
  Monte-Carlo replicates), their scenarios and wind seeds (common random numbers);
* :mod:`~layline.experiment.batch`: sailing runs as one kernel call per course; per-run summaries;
* :mod:`~layline.experiment.assembly`: the dataset and payoff matrices from the summaries
  (``run_experiment`` sails and assembles);
* :mod:`~layline.experiment.sweep`: chunks on dask.distributed, written as they finish, resumable;
* :mod:`~layline.experiment.casestudy` and :mod:`~layline.experiment.casestudy_report`: the seed's
  §6 case study and its Markdown report (its figures are drawn in :mod:`layline.viz.casestudy`).

The names below are re-exported for ``from layline.experiment import ...``; note that ``design``,
``sweep`` and ``casestudy`` here are the functions (import their modules as
``from layline.experiment.sweep import ...``). No matplotlib below layer 5.
"""

from layline.experiment.assembly import ExperimentResult, assemble, run_experiment
from layline.experiment.batch import MAX_TACKS, SUMMARY_VARS, concat_summaries, sail, sail_chunk
from layline.experiment.casestudy import (
    CASE_ALTERNATIVES,
    CASE_FIGURES,
    CASE_STUDY_P,
    SEED_TABLES,
    case_study_checks,
    case_study_entry,
    case_study_experiment,
    case_study_summary,
    case_study_tack_cost,
    case_study_tracks,
    casestudy,
)
from layline.experiment.casestudy_report import case_study_findings, case_study_report
from layline.experiment.design import RunSpec, combos, design, n_replicates, n_runs, run_spec, variant, wind_seed
from layline.experiment.schema import (
    Alternative,
    Classifier,
    Experiment,
    Factor,
    MonteCarlo,
    Outcome,
    Payoff,
    WindClass,
    exp_payload,
    experiment_from_dict,
    experiment_from_payload,
    experiment_hash,
    load_experiment,
    set_field,
)
from layline.experiment.sweep import read_chunk, sweep

__all__ = [
    "CASE_ALTERNATIVES", "CASE_FIGURES", "CASE_STUDY_P", "MAX_TACKS", "SEED_TABLES", "SUMMARY_VARS", "Alternative",
    "Classifier", "Experiment", "ExperimentResult", "Factor", "MonteCarlo", "Outcome", "Payoff", "RunSpec",
    "WindClass", "assemble", "case_study_checks", "case_study_entry", "case_study_experiment", "case_study_findings",
    "case_study_report", "case_study_summary", "case_study_tack_cost", "case_study_tracks", "casestudy", "combos",
    "concat_summaries", "design", "exp_payload", "experiment_from_dict", "experiment_from_payload",
    "experiment_hash", "load_experiment", "n_replicates", "n_runs", "read_chunk", "run_experiment", "run_spec",
    "sail", "sail_chunk", "set_field", "sweep", "variant", "wind_seed",
]
