"""The ``run`` command: a study file computed and written as a report folder."""

from __future__ import annotations

import sys

from .options import Command, add_executor
from .output import Output, infeasible_status
from .progress import Progress


def _run(args):
    from pathlib import Path

    from tqdm import tqdm

    from ..io.output_paths import check_report_folder
    from ..io.study_files import load_study
    from ..reporting.report_folder import write_report
    from ..reporting.studies import run_study, study_executor

    study = load_study(args.study)
    out_dir = check_report_folder(Path("reports") / study.name if args.out is None
                                  else args.out)
    with study_executor(study, args.executor, args.scheduler, args.workers) as runner, \
            tqdm(total=len(study.tables) + 1, desc=study.name, unit="table", delay=1.0,
                 disable=True if args.quiet else None, file=sys.stderr, leave=False) as bar:
        def progress(name):
            bar.set_postfix_str(f"{name} done", refresh=False)
            bar.update(1)
        tables = run_study(study, progress, Progress(runner, study.name, args.quiet))
        bar.set_postfix_str("report")
        write_report(study, tables, out_dir, runner.describe())
        bar.update(1)
    infeasible = sum(int((frame.status == "infeasible").sum()) for frame in tables.values()
                     if "status" in frame)
    rows = sum(len(frame) for frame in tables.values())
    return Output({"study": study.name, "out": str(out_dir), "tables": len(tables),
                   "rows": rows, "infeasible_rows": infeasible},
                  **infeasible_status(infeasible, rows, f"rows (the report is in {out_dir})"))


def _setup_run(p):
    p.add_argument("study", metavar="STUDY.toml",
                   help="the study file (schema: gfimu_design/io/study_files.py)")
    p.add_argument("--out", metavar="DIR",
                   help="report folder (new, empty, or a previous report: nothing else is "
                        "replaced); default reports/NAME")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_executor(p, study=True)


COMMANDS = (
    Command("run", "run a study file: report.html, one CSV per table and manifest.json in one "
                   "folder", _setup_run, _run,
            "run studies/lever_arm_tradeoff.toml --out my_report"),
)
