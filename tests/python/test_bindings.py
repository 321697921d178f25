"""The Python bindings (python/) against Debian's python3-questplus.

Watson's five published examples (tests/golden/quest/, Watson 2017, J. Vision
17(3):10), each replayed through questplus.QuestPlus and catra.QuestPlus
side by side with the example's fixed responses: the same stimulus at every
trial (and the published one), the same expected entropy, the same final
mode, means and marginal posteriors. Then the low-level GridPosterior and
every error a script can make.

Run by ctest (Python.BindingsReplayWatsonsExamplesAsQuestplusDoes) with
PYTHONPATH=build/python and CATRA_GOLDEN_QUEST=tests/golden/quest.
"""

import copy
import json
import os
import unittest

import numpy as np
import questplus

import catra

GOLDEN = os.environ.get("CATRA_GOLDEN_QUEST",
                        os.path.join(os.path.dirname(__file__), "..", "golden", "quest"))
OUTCOMES = dict(response=["correct", "incorrect"])


# The grids as questplus's own tests of these examples build them.
def examples():
    threshold = np.arange(-40, 0 + 1)
    yield "watson2017_threshold", dict(
        stim_domain=dict(intensity=threshold.copy()),
        param_domain=dict(threshold=threshold, slope=3.5, lower_asymptote=0.5, lapse_rate=0.02),
        func="weibull", stim_scale="dB")
    yield "watson2017_threshold_slope", dict(
        stim_domain=dict(intensity=threshold.copy()),
        param_domain=dict(threshold=threshold, slope=np.arange(2, 5 + 1), lower_asymptote=0.5, lapse_rate=0.02),
        func="weibull", stim_scale="dB")
    yield "watson2017_threshold_slope_lapse", dict(
        stim_domain=dict(intensity=threshold.copy()),
        param_domain=dict(threshold=threshold, slope=np.arange(2, 5 + 1), lower_asymptote=0.5,
                          lapse_rate=np.arange(0, 0.04 + 0.01, 0.01)),
        func="weibull", stim_scale="dB")
    yield "watson2017_mean_sd_lapse", dict(
        stim_domain=dict(intensity=np.arange(-10, 10 + 1)),
        param_domain=dict(mean=np.arange(-5, 5 + 1), sd=np.arange(1, 10 + 1),
                          lapse_rate=np.arange(0, 0.04 + 0.01, 0.01)),
        func="norm_cdf_2", stim_scale="linear")
    yield "watson2017_csf", dict(
        stim_domain=dict(contrast=np.arange(-50, 0 + 2, 2), spatial_freq=np.arange(0, 40 + 2, 2), temporal_freq=0),
        param_domain=dict(min_thresh=np.arange(-50, -30 + 2, 2), c0=np.arange(-60, -40 + 2, 2),
                          cf=np.arange(0.8, 1.6 + 0.2, 0.2), cw=0, slope=3, lower_asymptote=0.5, lapse_rate=0.01),
        func="csf", stim_scale="dB")


def load(name):
    with open(os.path.join(GOLDEN, name + ".json")) as f:
        spec = json.load(f)
    with open(os.path.join(GOLDEN, name + ".expected.json")) as f:
        expected = json.load(f)
    return spec["responses"], expected


class WatsonExamples(unittest.TestCase):
    def replay(self, name, grid, method):
        responses, expected = load(name)
        self.assertEqual(len(responses), len(expected["expected_next"]))
        ref = questplus.QuestPlus(outcome_domain=OUTCOMES, param_estimation_method=method, **copy.deepcopy(grid))
        ours = catra.QuestPlus(outcome_domain=OUTCOMES, param_estimation_method=method, **copy.deepcopy(grid))
        for trial, (response, published) in enumerate(zip(responses, expected["expected_next"]), start=1):
            want = ref.next_stim
            got = ours.next_stim
            self.assertEqual(got, want, f"{name} trial {trial}")
            for key, value in want.items():
                self.assertEqual(value, published[key], f"{name} trial {trial}: questplus against the published")
                self.assertIs(type(got[key]), type(value), f"{name} trial {trial}: {key}'s type")
            self.assertAlmostEqual(ours.entropy, ref.entropy, delta=1e-9 * abs(ref.entropy),
                                   msg=f"{name} trial {trial}: expected entropy")
            outcome = dict(response=response)
            ref.update(stim=want, outcome=outcome)
            ours.update(stim=got, outcome=outcome)
        return ref, ours, expected

    def test_all_five_trial_by_trial_and_their_estimates(self):
        for name, grid in examples():
            with self.subTest(example=name):
                ref, ours, expected = self.replay(name, grid, "mode")
                self.assertEqual(ours.param_estimate, ref.param_estimate)
                for key, value in ours.param_estimate.items():
                    self.assertAlmostEqual(value, expected["expected_mode"][key], places=9)
                # The means through the other estimation method, on the same posterior.
                ref.param_estimation_method = ours.param_estimation_method = "mean"
                for key, value in ref.param_estimate.items():
                    self.assertAlmostEqual(ours.param_estimate[key], value, delta=1e-9 * max(1.0, abs(value)))
                want = ref.marginal_posterior
                got = ours.marginal_posterior
                self.assertEqual(list(got), list(want))
                for key in want:
                    np.testing.assert_allclose(got[key], want[key], rtol=1e-9, atol=1e-15)
                np.testing.assert_allclose(ours.posterior, ref.posterior.values, rtol=1e-8, atol=1e-15)
                self.assertEqual(ours.stim_history, ref.stim_history)
                self.assertEqual(ours.resp_history, ref.resp_history)

    def test_min_n_entropy_draws_as_questplus_with_the_same_seed(self):
        name, grid = next(examples())
        responses, _ = load(name)
        options = dict(n=3, max_consecutive_reps=2, random_seed=20261221)
        ref = questplus.QuestPlus(outcome_domain=OUTCOMES, stim_selection_method="min_n_entropy",
                                  stim_selection_options=dict(options), **copy.deepcopy(grid))
        ours = catra.QuestPlus(outcome_domain=OUTCOMES, stim_selection_method="min_n_entropy",
                               stim_selection_options=dict(options), **copy.deepcopy(grid))
        for trial, response in enumerate(responses, start=1):
            want, got = ref.next_stim, ours.next_stim
            self.assertEqual(got, want, f"trial {trial}")
            ref.update(stim=want, outcome=dict(response=response))
            ours.update(stim=got, outcome=dict(response=response))

    def test_log10_and_linear_weibull_scales_match_questplus(self):
        for scale, intensities, thresholds in (("log10", np.linspace(-2, 0, 21), np.linspace(-2, 0, 21)),
                                               ("linear", np.linspace(0.01, 1, 21), np.linspace(0.05, 1, 20))):
            with self.subTest(scale=scale):
                grid = dict(stim_domain=dict(intensity=intensities),
                            param_domain=dict(threshold=thresholds, slope=np.array([2.0, 3.5]),
                                              lower_asymptote=0.5, lapse_rate=0.01),
                            func="weibull", stim_scale=scale, outcome_domain=OUTCOMES)
                ref = questplus.QuestPlus(**copy.deepcopy(grid))
                ours = catra.QuestPlus(**copy.deepcopy(grid))
                rng = np.random.RandomState(7)
                for trial in range(30):
                    want, got = ref.next_stim, ours.next_stim
                    self.assertEqual(got, want, f"{scale} trial {trial}")
                    outcome = dict(response=OUTCOMES["response"][int(rng.rand() < 0.3)])
                    ref.update(stim=want, outcome=outcome)
                    ours.update(stim=got, outcome=outcome)
                for key, value in ref.param_estimate.items():
                    self.assertAlmostEqual(ours.param_estimate[key], value, delta=1e-9 * max(1.0, abs(value)))

    def test_a_prior_on_some_parameters_and_defaults_for_missing_ones(self):
        grid = dict(stim_domain=dict(intensity=np.arange(-40, 1)),
                    param_domain=dict(threshold=np.arange(-40, 1), slope=np.arange(2, 6)),
                    prior=dict(threshold=np.exp(-0.5 * ((np.arange(-40, 1) + 20) / 6.0) ** 2)),
                    func="weibull", stim_scale="dB", outcome_domain=OUTCOMES)
        ref = questplus.QuestPlus(**copy.deepcopy(grid))
        ours = catra.QuestPlus(**copy.deepcopy(grid))
        np.testing.assert_allclose(ours.prior, ref.prior.values, rtol=1e-12)
        for response in ["correct", "correct", "incorrect", "correct", "incorrect", "correct"]:
            want, got = ref.next_stim, ours.next_stim
            self.assertEqual(got, want)
            ref.update(stim=want, outcome=dict(response=response))
            ours.update(stim=got, outcome=dict(response=response))
        self.assertEqual(list(ours.param_estimate), ["threshold", "slope"])
        for key, value in ref.param_estimate.items():
            self.assertAlmostEqual(ours.param_estimate[key], value, delta=1e-9 * max(1.0, abs(value)))


class QuestPlusErrors(unittest.TestCase):
    def grid(self, **changes):
        g = dict(stim_domain=dict(intensity=np.arange(-40, 1)),
                 param_domain=dict(threshold=np.arange(-40, 1), slope=3.5, lower_asymptote=0.5, lapse_rate=0.02),
                 outcome_domain=OUTCOMES, func="weibull", stim_scale="dB")
        g.update(changes)
        return g

    def assertRefused(self, text, **changes):
        with self.assertRaises(ValueError) as e:
            catra.QuestPlus(**self.grid(**changes))
        self.assertIn(text, str(e.exception))

    def test_each_bad_argument_is_named(self):
        self.assertRefused("known: weibull (dB)", func="gumbel")
        self.assertRefused("stim_scale='log2'", stim_scale="log2")
        self.assertRefused("norm_cdf_2 (linear)", func="norm_cdf", stim_scale="linear")
        self.assertRefused("min_entropy, min_n_entropy", stim_selection_method="best")
        self.assertRefused("mean, mode", param_estimation_method="median")
        self.assertRefused("stimulus dimensions intensity", stim_domain=dict(contrast=[1, 2]))
        self.assertRefused("not parameters of weibull", param_domain=dict(threshold=[1], sd=[2]))
        self.assertRefused("weibull needs threshold", param_domain=dict(slope=[2]))
        self.assertRefused("two outcomes", outcome_domain=dict(response=["a", "b", "c"]))
        self.assertRefused("do not appear in the parameter domain", prior=dict(sd=[1.0]))

    def test_bad_updates_leave_the_posterior_as_it_was(self):
        q = catra.QuestPlus(**self.grid())
        before = q.posterior.copy()
        for stim, outcome, text in ((dict(intensity=0.5), dict(response="correct"), "intensity"),
                                    (dict(contrast=0), dict(response="correct"), "needs exactly intensity"),
                                    (dict(intensity=-20), dict(response="maybe"), "'maybe' is not one of"),
                                    (dict(intensity=-20), dict(answer="correct"), "needs exactly 'response'")):
            with self.assertRaises(ValueError) as e:
                q.update(stim=stim, outcome=outcome)
            self.assertIn(text, str(e.exception))
        np.testing.assert_array_equal(q.posterior, before)
        self.assertEqual(q.stim_history, [])

    def test_deepcopy_is_independent(self):
        q = catra.QuestPlus(**self.grid())
        c = copy.deepcopy(q)
        q.update(stim=q.next_stim, outcome=dict(response="incorrect"))
        self.assertNotEqual(q.next_stim, c.next_stim)
        self.assertEqual(c.stim_history, [])


class LowLevelGridPosterior(unittest.TestCase):
    def make(self, **changes):
        args = dict(parameters=dict(threshold=np.arange(-40, 1), slope=[2.0, 3.5, 5.0],
                                    lower_asymptote=0.5, lapse_rate=[0.0, 0.02, 0.04]),
                    stimuli=dict(intensity=np.arange(-40, 1)), outcomes=["correct", "incorrect"])
        args.update(changes)
        return catra.GridPosterior("weibull_db", **args)

    def test_shapes_sums_and_summaries(self):
        p = self.make()
        self.assertEqual(p.parameter_names, ["threshold", "slope", "lower_asymptote", "lapse_rate"])
        self.assertEqual(p.posterior.shape, (41, 3, 1, 3))
        self.assertEqual(p.expected_entropies().shape, (41,))
        self.assertAlmostEqual(float(p.posterior.sum()), 1.0, places=12)
        # A uniform prior: the entropy is log of the number of points.
        self.assertAlmostEqual(p.entropy(), np.log(41 * 3 * 3), places=12)
        self.assertAlmostEqual(p.mean("threshold"), -20.0, places=12)
        self.assertAlmostEqual(p.sd("threshold"), np.sqrt((41 ** 2 - 1) / 12.0), places=9)
        choice = p.next()
        self.assertEqual(p.stimulus_at(choice.index), dict(intensity=choice.values[0]))
        self.assertAlmostEqual(choice.expected_entropy, float(p.expected_entropies().min()), places=12)
        for outcome in ("correct", 0, 1, "incorrect"):
            p.update(dict(intensity=-20), outcome)
        p.update([-25.0], "incorrect")
        self.assertEqual(p.responses, 5)
        self.assertEqual(p.outcome_counts, [2, 3])
        lo, hi = p.credible_interval("threshold", 0.95)
        self.assertLessEqual(lo, p.quantile("threshold", 0.5))
        self.assertLessEqual(p.quantile("threshold", 0.5), hi)
        np.testing.assert_allclose(p.marginal("threshold"), p.posterior.sum(axis=(1, 2, 3)), rtol=1e-12)
        self.assertIn(p.mode()["slope"], (2.0, 3.5, 5.0))

    def test_psi_marginal_ignores_the_lapse_rate_in_its_entropy(self):
        p = self.make(marginalise=["lapse_rate"])
        q = self.make()
        self.assertLess(p.criterion_entropy(), q.criterion_entropy())
        self.assertAlmostEqual(p.criterion_entropy(), np.log(41 * 3), places=12)

    def test_errors_are_python_exceptions_not_aborts(self):
        p = self.make()
        with self.assertRaisesRegex(ValueError, "weibull_db"):
            catra.GridPosterior("gumbel", parameters=dict(t=[1]), stimuli=dict(x=[1]), outcomes=["a", "b"])
        with self.assertRaisesRegex(ValueError, "outcome"):
            p.update(dict(intensity=-20), "maybe")
        with self.assertRaises(KeyError):
            p.update(dict(contrast=-20), "correct")
        with self.assertRaises(IndexError):
            p.update_index(41, 0)
        with self.assertRaises(IndexError):
            p.update_index(0, 2)
        with self.assertRaises(IndexError):
            p.stimulus_at(100)
        with self.assertRaises(KeyError):
            p.mean("sd")
        with self.assertRaisesRegex(ValueError, "prior"):
            self.make(prior=dict(sd=[1.0]))
        with self.assertRaisesRegex(ValueError, "numbers"):
            self.make(stimuli=dict(intensity="loud"))
        with self.assertRaisesRegex(ValueError, r"\[0, 1\]"):
            p.quantile("threshold", 1.5)
        self.assertEqual(p.responses, 0)

    def test_a_stimulus_off_the_grid_is_evaluated_where_it_was(self):
        # A display shows what its pixels allow: the posterior learns from the
        # stimulus shown, off the grid too (GridPosterior keeps its function).
        on, off = self.make(), self.make()
        on.update(dict(intensity=-20.0), "incorrect")
        off.update(dict(intensity=-20.0 + 1e-6), "incorrect")
        np.testing.assert_allclose(off.posterior, on.posterior, rtol=1e-4, atol=1e-12)
        self.assertFalse(np.array_equal(off.posterior, on.posterior))
        off.update(dict(intensity=-20.5), "correct")
        self.assertEqual(off.responses, 2)

    def test_names_and_version(self):
        self.assertIn("weibull_log10", catra.psychometric_names())
        self.assertRegex(catra.__version__, r"^\d+\.\d+\.\d+")


if __name__ == "__main__":
    unittest.main()
