"""Parameter studies: many variants of a case, many speeds, resumable and parallel.

One module per job:

- :mod:`~monorail_exu.studies.spec`: the study file (``format: monorail-study/1``),
  its schema and :func:`load_study`;
- :mod:`~monorail_exu.studies.variants`: study keys checked, variants planned and built;
- :mod:`~monorail_exu.studies.study`: :class:`Study` and its tasks (a variant at a speed);
- :mod:`~monorail_exu.studies.tasks`: task keys and the task cache (``<out>/tasks/``);
- :mod:`~monorail_exu.studies.work`: the unit of work, :func:`~monorail_exu.studies.work.run_task`;
- :mod:`~monorail_exu.studies.executors`: in this process, a local process pool, or Dask;
- :mod:`~monorail_exu.studies.table`: the rows and ``study.csv``;
- :mod:`~monorail_exu.studies.folder`: the results folder and the files written in it;
- :mod:`~monorail_exu.studies.run`: :func:`run_study` and :class:`StudyResult`;
- :mod:`~monorail_exu.studies.plots`: sensitivity plots.

The command ``monorail-exu study`` is in :mod:`monorail_exu.cli.study`.
"""
from monorail_exu.studies.plots import DEFAULT_METRICS, plot_sensitivity, plot_sensitivity_panels, write_study_plots
from monorail_exu.studies.run import StudyResult, run_study
from monorail_exu.studies.spec import load_study
from monorail_exu.studies.study import Study, Task
from monorail_exu.studies.work import TIMING_KEYS

__all__ = ["DEFAULT_METRICS", "TIMING_KEYS", "Study", "StudyResult", "Task", "load_study", "plot_sensitivity",
           "plot_sensitivity_panels", "run_study", "write_study_plots"]
