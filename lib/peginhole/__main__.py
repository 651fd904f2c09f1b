"""Command line: ``python -m peginhole {reproduce,report,verify,list}`` (see :mod:`peginhole.runner`
and :mod:`peginhole.verify`)."""

from __future__ import annotations

import argparse
import sys

from pathlib import Path

from peginhole import cluster, ledger, paths, runner, timings, verify


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m peginhole", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("reproduce", help="regenerate notebooks, claims.json and REPORT.md")
    r.add_argument("--quick", action="store_true", help="reduced budgets; output in build/quick")
    r.add_argument("--only", nargs="+", metavar="NN", help="notebook numbers, e.g. --only 01 04")
    r.add_argument("--jobs", type=int, default=None, help="processes (default: the cores present)")
    r.add_argument("-p", "--parameter", nargs=2, action="append", metavar=("NAME", "VALUE"),
                   default=[], help="override a notebook parameter (repeatable)")
    r.add_argument("--fresh", action="store_true", help="ignore (delete) cached stages first")
    r.add_argument("--build-dir", default=None, help="write notebooks, results and cache here")
    r.add_argument("--in-place", action="store_true",
                   help="with -p: rewrite the committed notebooks and results/ anyway "
                        "(default: such runs go to build/custom)")
    r.add_argument("--quiet", action="store_true", help="do not stream the notebooks' output")
    r.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="run notebooks and their seeds on this Dask scheduler, e.g. tcp://10.0.0.5:8786 "
                        "(default: $PEGINHOLE_SCHEDULER; unset: this machine)")
    rep = sub.add_parser("report", help="re-render claims.json, REPORT.md (and the README's blocks) "
                                        "from recorded values")
    rep.add_argument("--quick", action="store_true", help="the quick run's report in build/quick")
    v = sub.add_parser("verify", help="rerun notebooks at their committed parameters with nothing cached and "
                                      "compare their claims with the committed ones")
    v.add_argument("--only", nargs="+", metavar="NN", help="notebook numbers, e.g. --only 00 04 (default: all)")
    v.add_argument("--jobs", type=int, default=None, help="processes (default: the cores present)")
    v.add_argument("--build-dir", default=str(paths.BUILD_DIR / "verify"),
                   help="where the rerun writes (default: build/verify; its cache is cleared first)")
    v.add_argument("--against", default=None, metavar="DIR",
                   help="do not run: compare the claims of an earlier rerun (DIR/claims or DIR/results/claims)")
    v.add_argument("--tolerance", type=float, default=1.0,
                   help="largest move of a claim's mean, in half-widths of its committed 95%% CI (default 1)")
    v.add_argument("--quiet", action="store_true", help="do not stream the notebooks' output")
    v.add_argument("--scheduler", default=None, metavar="ADDRESS", help="as for reproduce")
    sub.add_parser("list", help="list the notebooks and their parameters")
    return p


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        if args.command == "reproduce":
            plan = runner.make_plan(quick=args.quick, only=args.only, jobs=args.jobs,
                                    params=[tuple(x) for x in args.parameter],
                                    build_dir=args.build_dir, in_place=args.in_place,
                                    scheduler=args.scheduler)
            return runner.reproduce(plan, fresh=args.fresh, log=not args.quiet)
        if args.command == "verify":
            return _verify(args)
        if args.command == "report":
            out = paths.results_dir(args.quick)
            # the committed results: the README's report and targets blocks are refreshed with them
            readme = None if args.quick else paths.REPO_ROOT / "README.md"
            title = "Replication report" + (" (quick budgets)" if args.quick else "")
            for path in runner.write_report(out, title, readme):
                print(paths.relative(path))
            # each notebook's latest timed run beside what it would take on a Dask cluster
            table = timings.notebook_lines(timings.read(out), timings.claims_digests(out))
            if len(table) > 2:
                print("\n".join(["", *table]))
            return 0
        for key, path in runner.discover().items():
            params = runner.notebook_parameters(path)
            print(f"{key}  {path.name}: " + ", ".join(f"{k}={v}" for k, v in params.items()))
        return 0
    except (runner.RunnerError, ledger.LedgerError, cluster.SchedulerError, verify.VerifyError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # before any notebook started (a run in progress says more itself)
        print("interrupted: nothing was written", file=sys.stderr)
        return 130


def _verify(args: argparse.Namespace) -> int:
    """``verify``: a fresh rerun into ``--build-dir`` (or the results in ``--against``) against results/."""
    if not (args.tolerance >= 0):
        raise verify.VerifyError(f"--tolerance {args.tolerance:g}: must be >= 0 (CI half-widths)")
    if args.against is not None:
        rerun_dir = next((d for d in (Path(args.against), Path(args.against) / "results") if (d / "claims").is_dir()), None)
        if rerun_dir is None:
            raise verify.VerifyError(f"--against {args.against}: no claims folder there or in its results folder")
        plan = runner.make_plan(only=args.only, jobs=args.jobs)
    else:
        plan = runner.make_plan(only=args.only, jobs=args.jobs, build_dir=args.build_dir, scheduler=args.scheduler)
        print(_expected_time(plan), flush=True)
        rc = runner.reproduce(plan, fresh=True, log=not args.quiet)
        if rc:
            return rc
        rerun_dir = plan.results_dir
    checks = verify.compare_dirs(paths.RESULTS_DIR, rerun_dir, [p.stem for p in plan.notebooks.values()],
                                 tolerance=args.tolerance)
    print(f"claims of {paths.relative(rerun_dir)} against the committed {paths.relative(paths.RESULTS_DIR)}:")
    print("\n".join(verify.report_lines(checks, args.tolerance)))
    return 0 if verify.agrees(checks) else 1


def _expected_time(plan: runner.Plan) -> str:
    """What the committed timings say a fresh run of the plan's notebooks takes (run one at a time),
    naming the times that predate the committed claims (the notebook changed since it was timed)."""
    recorded = timings.read(paths.RESULTS_DIR)
    current = timings.claims_digests(paths.RESULTS_DIR)
    parts, total, missing = [], 0.0, []
    for stem in (p.stem for p in plan.notebooks.values()):
        seconds = recorded.get(stem)
        if not isinstance(seconds, (int, float)):
            missing.append(stem)
            continue
        total += seconds
        stale = " (timed before its committed claims: may differ)" if timings.predates(recorded, stem, current) else ""
        parts.append(f"{stem} {seconds / 60:.0f} min{stale}")
    if not parts:
        return "verify: no recorded full-run time for these notebooks"
    line = f"verify: the latest timed full runs of these notebooks took {total / 60:.0f} min: " + ", ".join(parts)
    return line + (f"; no time recorded for {', '.join(missing)}" if missing else "")

if __name__ == "__main__":
    sys.exit(main())
