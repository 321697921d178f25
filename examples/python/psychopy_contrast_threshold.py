#!/usr/bin/env python3
"""A contrast-threshold experiment in PsychoPy's style, on catra's QUEST+.

Two-alternative forced choice: a grating appears left or right of a fixation
point and the observer says which side. catra.QuestPlus (the questplus
package's interface, catra's grid posterior) picks each trial's contrast in
dB; after --trials trials the threshold and slope estimates are printed.

With PsychoPy installed and --psychopy, the trials are drawn in a PsychoPy
window and answered with the arrow keys. Without it (the default) a
simulated observer answers, a Weibull psychometric function with a
threshold and slope of your choosing, so the script runs anywhere catra is
installed:

    python3 examples/python/psychopy_contrast_threshold.py --trials 40 --true-threshold -22

The structure is PsychoPy's usual trial loop: set up, then for each trial
ask the staircase, present, collect the response, tell the staircase.
"""

import argparse
import math
import sys

import numpy as np

import catra


def weibull_db(x_db, threshold_db, slope, guess=0.5, lapse=0.02):
    """Watson 2017, Eq. 11: P(correct) at contrast x (dB)."""
    return 1 - lapse - (1 - guess - lapse) * math.exp(-10 ** (slope * (x_db - threshold_db) / 20))


class SimulatedObserver:
    def __init__(self, threshold_db, slope, seed):
        self.threshold_db = threshold_db
        self.slope = slope
        self.rng = np.random.default_rng(seed)

    def respond(self, contrast_db, side):
        correct = self.rng.random() < weibull_db(contrast_db, self.threshold_db, self.slope)
        return side if correct else ("right" if side == "left" else "left")


class PsychoPyScreen:
    """A PsychoPy window: a grating left or right, arrow keys to answer."""

    def __init__(self):
        from psychopy import core, event, visual  # noqa: F401  (PsychoPy is optional)
        self.event = event
        self.core = core
        self.win = visual.Window(size=(1024, 768), units="deg", monitor="testMonitor", color=0)
        self.fixation = visual.TextStim(self.win, text="+", height=1)
        self.grating = visual.GratingStim(self.win, tex="sin", mask="gauss", size=4, sf=2)

    def respond(self, contrast_db, side):
        self.grating.contrast = 10 ** (contrast_db / 20)
        self.grating.pos = (-5 if side == "left" else 5, 0)
        self.fixation.draw()
        self.grating.draw()
        self.win.flip()
        self.core.wait(0.3)
        self.fixation.draw()
        self.win.flip()
        key = self.event.waitKeys(keyList=["left", "right", "escape"])[0]
        if key == "escape":
            self.win.close()
            sys.exit("stopped by the observer")
        return key


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--trials", type=int, default=40, help="number of trials (40)")
    parser.add_argument("--psychopy", action="store_true", help="draw in a PsychoPy window (PsychoPy must be installed)")
    parser.add_argument("--true-threshold", type=float, default=-20.0, help="simulated observer's threshold, dB (-20)")
    parser.add_argument("--true-slope", type=float, default=3.5, help="simulated observer's slope (3.5)")
    parser.add_argument("--seed", type=int, default=1, help="seed of the simulated observer and the sides (1)")
    args = parser.parse_args()
    if args.trials < 1:
        parser.error("--trials must be >= 1")

    # The staircase: Watson's "Implementation" example grid (threshold -40..0
    # dB, slope 2..5; guess 0.5 for 2AFC, lapse 0.02).
    contrasts_db = np.arange(-40, 0 + 1)
    staircase = catra.QuestPlus(
        stim_domain=dict(intensity=contrasts_db),
        param_domain=dict(threshold=contrasts_db, slope=np.arange(2, 5 + 1), lower_asymptote=0.5, lapse_rate=0.02),
        outcome_domain=dict(response=["Correct", "Incorrect"]),
        func="weibull", stim_scale="dB", param_estimation_method="mean")

    if args.psychopy:
        try:
            screen = PsychoPyScreen()
        except ImportError:
            sys.exit("--psychopy: PsychoPy is not installed (pip install psychopy); run without it to simulate")
    else:
        screen = SimulatedObserver(args.true_threshold, args.true_slope, args.seed)
    sides = np.random.default_rng(args.seed + 1)

    for trial in range(1, args.trials + 1):
        stim = staircase.next_stim
        side = "left" if sides.random() < 0.5 else "right"
        answer = screen.respond(stim["intensity"], side)
        outcome = "Correct" if answer == side else "Incorrect"
        staircase.update(stim=stim, outcome=dict(response=outcome))
        print(f"trial {trial:3d}: contrast {stim['intensity']:4d} dB, {side:5s} -> {outcome}")

    estimate = staircase.param_estimate
    print(f"threshold {estimate['threshold']:.1f} dB (SD {staircase.grid_posterior.sd('threshold'):.1f}), "
          f"slope {estimate['slope']:.2f}")
    if not args.psychopy:
        print(f"simulated observer: threshold {args.true_threshold:.1f} dB, slope {args.true_slope:.2f}")


if __name__ == "__main__":
    main()
