#!/usr/bin/env python3
"""Python-side speed of catra.QuestPlus against the questplus package.

Both run Watson's five published examples (tests/golden/quest/) in one
process, trial by trial with the examples' responses: one trial is
``next_stim`` then ``update``, construction (the likelihood table) is timed
apart. Each library's time is the best of --repeats runs (least disturbed by
the machine). Prints a table and the ratio questplus / catra per example and
over all trials; --json writes the figures machine-readably.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/questplus_bench.py
"""

import argparse
import copy
import json
import os
import sys
import time

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(here, "..", "python"))

import questplus  # noqa: E402

import catra  # noqa: E402
from test_bindings import OUTCOMES, examples, load  # noqa: E402


def run(cls, grid, responses):
    t0 = time.perf_counter()
    q = cls(outcome_domain=OUTCOMES, **copy.deepcopy(grid))
    t1 = time.perf_counter()
    chosen = []
    for response in responses:
        stim = q.next_stim
        chosen.append(stim)
        q.update(stim=stim, outcome=dict(response=response))
    t2 = time.perf_counter()
    return t1 - t0, t2 - t1, chosen


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs per library and example; the best counts (3)")
    parser.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    args = parser.parse_args()
    if args.repeats < 1:
        parser.error("--repeats must be >= 1")

    rows = []
    for name, grid in examples():
        responses, _ = load(name)
        best = {}
        for label, cls in (("questplus", questplus.QuestPlus), ("catra", catra.QuestPlus)):
            runs = [run(cls, grid, responses) for _ in range(args.repeats)]
            best[label] = (min(r[0] for r in runs), min(r[1] for r in runs), runs[0][2])
            print(f"  {name}: {label} done", file=sys.stderr)
        if best["questplus"][2] != best["catra"][2]:
            sys.exit(f"{name}: the two chose different stimuli; the timing would compare different work")
        rows.append(dict(example=name, trials=len(responses),
                         questplus_setup_s=best["questplus"][0], catra_setup_s=best["catra"][0],
                         questplus_trial_ms=1e3 * best["questplus"][1] / len(responses),
                         catra_trial_ms=1e3 * best["catra"][1] / len(responses)))

    print(f"catra {catra.__version__}, questplus {questplus.__version__}, best of {args.repeats}")
    print(f"{'example':34} {'trials':>6} {'questplus ms/trial':>19} {'catra ms/trial':>15} {'ratio':>7} "
          f"{'setup ratio':>12}")
    for r in rows:
        r["ratio"] = r["questplus_trial_ms"] / r["catra_trial_ms"]
        r["setup_ratio"] = r["questplus_setup_s"] / r["catra_setup_s"]
        print(f"{r['example']:34} {r['trials']:6d} {r['questplus_trial_ms']:19.3f} {r['catra_trial_ms']:15.3f} "
              f"{r['ratio']:7.1f} {r['setup_ratio']:12.1f}")
    total_q = sum(r["questplus_trial_ms"] * r["trials"] for r in rows)
    total_c = sum(r["catra_trial_ms"] * r["trials"] for r in rows)
    print(f"all {sum(r['trials'] for r in rows)} trials: questplus {total_q / 1e3:.2f} s, catra {total_c / 1e3:.3f} s, "
          f"ratio {total_q / total_c:.1f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(catra=catra.__version__, questplus=questplus.__version__, repeats=args.repeats,
                           examples=rows, ratio_all=total_q / total_c), f, indent=1)


if __name__ == "__main__":
    main()
