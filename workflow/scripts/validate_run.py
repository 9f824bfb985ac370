#!/usr/bin/env python3
"""One validation run (a run of pipeline.validation.specs) into a run folder,
and its result.json (pipeline.validation.runner says what each ``expect`` does).

    validate_run.py RUN_JSON OUTDIR [--sample PATH] [--np N] [--lock /tmp/cpu.lock]
                    [--postproc JSON] [--instrument] [--ledger-every 50] [--reduce-only]

result.json always has ``status`` (ok / guard_stopped / failed) and
``message``; the exit code is 0 when the outcome is the expected one.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from pipeline.validation.runner import run_validation


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_json")
    ap.add_argument("outdir", type=Path)
    ap.add_argument("--sample", type=Path)
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--lock", default="/tmp/cpu.lock")
    ap.add_argument("--postproc", default="{}")
    ap.add_argument("--instrument", action="store_true")
    ap.add_argument("--ledger-every", type=int, default=50)
    ap.add_argument("--timeout-s", type=float)
    ap.add_argument("--reduce-only", action="store_true", help="redo the reduction of a finished run")
    a = ap.parse_args(argv)
    code, res = run_validation(json.loads(a.run_json), a.outdir, sample=a.sample, np=a.np, lock=a.lock,
                               postproc=json.loads(a.postproc), instrument=a.instrument,
                               ledger_every=a.ledger_every, timeout_s=a.timeout_s, reduce_only=a.reduce_only)
    (a.outdir / "result.json").write_text(json.dumps(res, indent=1, default=float))
    print(f"{a.outdir.name}: {res['status']}: {res['message'][:300]}")
    return code


if __name__ == "__main__":
    from postproc.errors import install_warning_format
    install_warning_format()        # run logs name no path of this machine
    raise SystemExit(main())
