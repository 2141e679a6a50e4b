"""lbmpc campaign SPEC.json --out DIR [--scheduler tcp://HOST:PORT | --scheduler-file F] [--workers K] [--resume]
[--group-by AXES] [--baseline AXIS=VALUE] [--no-plot] [--quiet]: docs/campaigns.md. Exit codes as the lbmpc CLI's:
0 done (flights that failed are rows with their error), 1 bad input or usage, 2 internal error,
130 interrupted."""
import argparse
import sys


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit code 1, as every lbmpc command's usage errors
        print(f"lbmpc campaign: {message} (lbmpc campaign --help)", file=sys.stderr)
        sys.exit(1)


def main(argv=None):
    parser = _Parser(
        prog="lbmpc campaign",
        description="Fly many simulated closed loops on a Dask cluster: one table, a summary, plots (docs/campaigns.md)")
    parser.add_argument("spec", help="campaign spec (JSON: base, grid and/or flights, group_by)")
    parser.add_argument("--out", required=True, help="results directory (flights/, table.csv, table.json, summary.csv, PNGs)")
    parser.add_argument("--scheduler", help="address of a running Dask scheduler, tcp://HOST:PORT "
                        "(default: a local cluster)")
    parser.add_argument("--scheduler-file", help="the file `dask-scheduler --scheduler-file FILE` wrote (Slurm, shared disks)")
    parser.add_argument("--workers", type=int, help="local cluster: worker processes (default: one per core)")
    parser.add_argument("--resume", action="store_true", help="finish the campaign in --out: run only the missing flights")
    parser.add_argument("--group-by", help="comma-separated axes of the summary (default: the spec's group_by)")
    parser.add_argument("--baseline", help="AXIS=VALUE, e.g. oracle=none: each flight's figures as a ratio of the "
                        "flight with that value and the same other axes (default: the spec's baseline)")
    parser.add_argument("--no-plot", action="store_true", help="skip the PNG plots")
    parser.add_argument("--quiet", action="store_true", help="no progress bar and no summary on stdout")
    args = parser.parse_args(argv)

    try:
        import distributed  # noqa: F401
        import pandas  # noqa: F401
    except ImportError as e:
        print(f"lbmpc campaign: needs Dask's distributed and pandas ({e}); on Debian: "
              "bash scripts/install-deps.sh python3-distributed python3-pandas", file=sys.stderr)
        return 1
    from . import SpecError, run, table

    try:
        result = run(args.spec, args.out, scheduler=args.scheduler, workers=args.workers, resume=args.resume,
                     group_by=args.group_by, plot=not args.no_plot, progress=not args.quiet,
                     scheduler_file=args.scheduler_file, baseline=args.baseline)
    except SpecError as e:
        print(f"lbmpc campaign: {e}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"\nlbmpc campaign: interrupted; the finished flights are in {args.out}/flights, "
              "--resume runs the rest", file=sys.stderr)
        return 130
    except Exception as e:  # a bug, or a cluster that broke down: the trace, then one line
        import traceback

        traceback.print_exc()
        print(f"lbmpc campaign: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        frame = result.table
        errors = int((frame["error"] != "").sum())
        print(f"campaign {result.campaign.name}: {len(frame)} flights ({result.flights_run} run now), "
              f"{errors} ended in an error; table {args.out}/table.csv")
        print(table.text(result.summary, result.group_by))
    return 0


if __name__ == "__main__":
    sys.exit(main())
