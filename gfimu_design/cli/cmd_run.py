"""The ``run`` command: a study file computed and written as a report folder."""

from __future__ import annotations

import contextlib
import sys
from pathlib import Path

from .options import Command, add_executor, executor
from .output import Output


def _run(args):
    from tqdm import tqdm

    from ..reporting.report_folder import write_report
    from ..reporting.studies import load_study, run_study

    study = load_study(args.study)
    out_dir = Path(args.out) if args.out else Path("reports") / study.name
    runner = executor(args) if args.executor else contextlib.nullcontext()
    with runner as chosen, tqdm(total=len(study.tables) + 1, desc=study.name, unit="table",
                                delay=1.0, disable=True if args.quiet else None,
                                file=sys.stderr, leave=False) as bar:
        def progress(name):
            bar.set_postfix_str(f"{name} done", refresh=False)
            bar.update(1)
        tables = run_study(study, progress, chosen)
        bar.set_postfix_str("report")
        write_report(study, tables, out_dir)
        bar.update(1)
    infeasible = sum(int((frame.status == "infeasible").sum()) for frame in tables.values()
                     if "status" in frame)
    return Output({"study": study.name, "out": str(out_dir), "tables": len(tables),
                   "rows": sum(len(frame) for frame in tables.values()),
                   "infeasible_rows": infeasible})


def _setup_run(p):
    p.add_argument("study", metavar="STUDY.toml",
                   help="the study file (schema: gfimu_design/reporting/studies.py)")
    p.add_argument("--out", metavar="DIR", help="report folder; default reports/NAME")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    add_executor(p, default=None)


COMMANDS = (
    Command("run", "run a study file: report.html, one CSV per table and manifest.json in one "
                   "folder", _setup_run, _run),
)
