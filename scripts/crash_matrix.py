#!/usr/bin/env python3
"""The crash matrix (issue 12): sessions killed with SIGKILL at random points
and resumed, against the same session run without interruption.

For each prototype and strategy, one session is killed KILLS times at random
moments (uniform over 1.1 x the uninterrupted session's wall time, so some
kills land while the maps and images are written), each time resumed with
`catra screen --resume`, and then run to its end. Checked after every kill:
the log passes SQLite's integrity check and holds every answer it held
before (same index, same answer: nothing lost or rewritten). At the end: the
same number of answers and the same maps.json (timings aside) as the
uninterrupted session, and no temporary file left behind. Prints one row per
cell and a total; exit 1 on any loss or difference.

  scripts/crash_matrix.py --catra build/apps/catra --kills 50 --out /tmp/crash
"""
import argparse
import json
import os
import random
import signal
import sqlite3
import subprocess
import sys
import time


def answers(db):
    if not os.path.exists(db):
        return []
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=30)
    try:
        ok = con.execute("PRAGMA integrity_check").fetchone()[0]
        if ok != "ok":
            raise SystemExit(f"{db}: integrity_check says {ok}")
        return con.execute("SELECT idx, response_json FROM trials ORDER BY idx").fetchall()
    except sqlite3.OperationalError:
        return None  # created but no schema yet: killed while creating it
    finally:
        con.close()


def maps(path):
    with open(path) as f:
        j = json.load(f)
    j.pop("planner_ms", None)
    return j


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--catra", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--kills", type=int, default=50)
    p.add_argument("--seed", type=int, default=12)
    p.add_argument("--eye", default=os.path.join(os.path.dirname(__file__), "..", "tests", "golden", "eyes",
                                                 "e3-cortical.toml"))
    p.add_argument("--prototypes", default="phone,dual_lcd,dlp_mask")
    p.add_argument("--strategies", default="paper,quest,bayes")
    p.add_argument("--max-responses", type=int, default=0,
                   help="cap each session (0: none); a cap keeps bayes on the DLP affordable")
    p.add_argument("--pace-ms", type=int, default=2, help="pacing of the live part, so kills spread over it")
    a = p.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    base = ["screen", "--quiet", "--eye", a.eye, "--seed", "3"]
    if a.max_responses:
        base += ["--max-responses", str(a.max_responses)]
    rows, failures, total_kills, total_answers = [], 0, 0, 0
    for proto in a.prototypes.split(","):
        for strategy in a.strategies.split(","):
            cell = f"{proto}-{strategy}"
            ref_dir, run_dir = os.path.join(a.out, cell + "-ref"), os.path.join(a.out, cell + "-killed")
            for d in (ref_dir, run_dir):
                subprocess.run(["rm", "-rf", d], check=True)
            args = base + ["--prototype", proto, "--strategy", strategy]
            t0 = time.monotonic()
            subprocess.run([a.catra] + args + ["--out", ref_dir, "--pace-ms", str(a.pace_ms)], check=True)
            wall = time.monotonic() - t0
            expected = maps(os.path.join(ref_dir, "maps.json"))
            kept, lost, kills = [], 0, 0
            # Until KILLS processes have been killed (a run that ends before its
            # moment is not a kill; at most 4 x KILLS runs).
            k = -1
            while kills < a.kills and k < 4 * a.kills:
                k += 1
                cmd = [a.catra] + (["screen", "--quiet", "--resume", run_dir, "--pace-ms", str(a.pace_ms)]
                                   if os.path.exists(os.path.join(run_dir, "session.sqlite"))
                                   else args + ["--out", run_dir, "--pace-ms", str(a.pace_ms)])
                proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
                try:
                    proc.wait(timeout=rng.uniform(0.0, 1.1 * wall))
                except subprocess.TimeoutExpired:
                    proc.send_signal(signal.SIGKILL)
                    proc.wait()
                    kills += 1
                err = proc.stderr.read().decode()
                if proc.returncode not in (0, -signal.SIGKILL):
                    # A session folder without a log yet (killed before it was
                    # made) starts afresh; anything else is a failure.
                    if "no session log" in err or "not a catra session log" in err:
                        subprocess.run(["rm", "-rf", run_dir], check=True)
                    else:
                        print(f"{cell}: run {k} exited {proc.returncode}: {err}", file=sys.stderr)
                        failures += 1
                now = answers(os.path.join(run_dir, "session.sqlite"))
                if now is None:
                    subprocess.run(["rm", "-rf", run_dir], check=True)
                    now = []
                if now[: len(kept)] != kept:
                    lost += 1
                kept = now
            final = subprocess.run([a.catra, "screen", "--quiet", "--resume", run_dir] if os.path.exists(
                os.path.join(run_dir, "session.sqlite")) else [a.catra] + args + ["--out", run_dir],
                stderr=subprocess.PIPE)
            same = final.returncode == 0 and maps(os.path.join(run_dir, "maps.json")) == expected
            n = len(answers(os.path.join(run_dir, "session.sqlite")) or [])
            # A kill while maps.json or an image was written leaves a
            # temporary file; the resume removes it.
            leftovers = [f for d in (run_dir, os.path.join(run_dir, "images")) if os.path.isdir(d)
                         for f in os.listdir(d) if ".partial-" in f]
            if leftovers:
                print(f"{cell}: temporary files left: {leftovers}", file=sys.stderr)
            ok = same and lost == 0 and n == expected["responses"]["total"] and not leftovers
            failures += 0 if ok else 1
            total_kills += kills
            total_answers += n
            rows.append((cell, kills, n, lost, "identical" if same else "DIFFERENT"))
            print(f"{cell:22s} kills {kills:3d}  answers {n:5d}  lost {lost}  maps {rows[-1][4]}", flush=True)
    print(f"total: {total_kills} kills, {total_answers} answers in the final logs, "
          f"{failures} failures")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
