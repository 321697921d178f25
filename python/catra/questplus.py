"""QUEST+ with the interface of the ``questplus`` package (version 2019.4, as
Debian's python3-questplus ships it), computed by catra's grid posterior.

A script written for ``questplus``::

    from questplus import QuestPlus
    q = QuestPlus(stim_domain=dict(intensity=contrasts), param_domain=...,
                  outcome_domain=dict(response=['Correct', 'Incorrect']),
                  func='weibull', stim_scale='dB')
    stim = q.next_stim
    q.update(stim=stim, outcome=dict(response='Correct'))
    q.param_estimate, q.marginal_posterior

runs unchanged with ``from catra import QuestPlus``, choosing the same
stimuli trial by trial (tests/python/test_bindings.py replays Watson's five
published examples through both).

What is the same: the arguments and their defaults; the functions
``weibull`` (``stim_scale`` ``dB``, ``log10`` or ``linear``), ``csf``
(``dB``) and ``norm_cdf_2`` (``linear``); parameters missing from
``param_domain`` take questplus's defaults (slope 3.5, lower_asymptote 0.01,
lapse_rate 0.01) without becoming posterior dimensions (but, as in questplus,
they come with each ``next_stim``); the stimulus of least
expected entropy, the first in questplus's row-major order on an exact tie;
``min_n_entropy`` with NumPy's RandomState (one stimulus dimension);
``param_estimate`` by ``mean`` or ``mode``; ``marginal_posterior``;
``entropy``, ``stim_history``, ``resp_history``; the types of the stimulus
values returned (those of the domain's elements). catra adds
``grid_posterior``, the GridPosterior underneath (SDs, quantiles, credible
intervals).

What differs: ``prior`` and ``posterior`` are NumPy arrays (axes in
``param_domain`` order), not xarray DataArrays; ``likelihoods``, ``to_json``
and ``from_json`` are not provided (``copy.deepcopy`` is); questplus's
``norm_cdf`` (whose lapse rate is its lower asymptote) is not provided, and
an unknown function or scale is a ValueError naming the known ones.
"""

from copy import deepcopy
from typing import Optional

import numpy as np

from catra._planner import GridPosterior

# (questplus func, stim_scale) -> catra's psychometric function
# (planner/psychometric.h). The parameter and stimulus names are the same.
_FUNCTIONS = {
    ("weibull", "dB"): "weibull_db",
    ("weibull", "log10"): "weibull_log10",
    ("weibull", "linear"): "weibull",
    ("csf", "dB"): "csf_weibull_db",
    ("norm_cdf_2", "linear"): "normal_cdf",
}

# questplus's keyword defaults (questplus/psychometric_function.py): a
# parameter missing from param_domain is fixed at these.
_DEFAULTS = {
    "weibull": {"slope": 3.5, "lower_asymptote": 0.01, "lapse_rate": 0.01},
    "csf": {"slope": 3.5, "lower_asymptote": 0.01, "lapse_rate": 0.01},
    "norm_cdf_2": {"lapse_rate": 0.01},
}

# questplus's stimulus axis order in its expected-entropy array, which sets
# the row-major order of its argmin (the order xarray broadcasting leaves in
# its psychometric function), and the function's parameters.
_STIMULI = {
    "weibull": ["intensity"],
    "csf": ["contrast", "spatial_freq", "temporal_freq"],
    "norm_cdf_2": ["intensity"],
}
_PARAMETERS = {
    "weibull": ["threshold", "slope", "lower_asymptote", "lapse_rate"],
    "csf": ["c0", "cf", "cw", "min_thresh", "slope", "lower_asymptote", "lapse_rate"],
    "norm_cdf_2": ["mean", "sd", "lapse_rate"],
}

# questplus/_constants.py
_DEFAULT_N = 4
_DEFAULT_MAX_CONSECUTIVE_REPS = 2
_DEFAULT_RANDOM_SEED = None


def _ensure_ndarray(x: dict) -> dict:
    return {k: np.atleast_1d(v) for k, v in deepcopy(x).items()}


def _item(v):
    return v.item() if hasattr(v, "item") else v


class QuestPlus:
    def __init__(self, *,
                 stim_domain: dict,
                 param_domain: dict,
                 outcome_domain: dict,
                 prior: Optional[dict] = None,
                 func: str,
                 stim_scale: str,
                 stim_selection_method: str = 'min_entropy',
                 stim_selection_options: Optional[dict] = None,
                 param_estimation_method: str = 'mean'):
        """A QUEST+ procedure; the arguments are questplus.QuestPlus's."""
        if (func, stim_scale) not in _FUNCTIONS:
            known = ", ".join(f"{f} ({s})" for f, s in _FUNCTIONS)
            raise ValueError(f"unknown psychometric function or stimulus scale: func={func!r}, "
                             f"stim_scale={stim_scale!r} (known: {known})")
        if stim_selection_method not in ("min_entropy", "min_n_entropy"):
            raise ValueError(f"unknown stim_selection_method {stim_selection_method!r} "
                             "(known: min_entropy, min_n_entropy)")
        if param_estimation_method not in ("mean", "mode"):
            raise ValueError(f"unknown param_estimation_method {param_estimation_method!r} (known: mean, mode)")
        if len(outcome_domain) != 1:
            raise ValueError("outcome_domain: one outcome dimension, with two values")
        self.func = func
        self.stim_scale = stim_scale
        self.stim_domain = _ensure_ndarray(stim_domain)
        self.param_domain = _ensure_ndarray(param_domain)
        self.outcome_domain = _ensure_ndarray(outcome_domain)

        stimuli = _STIMULI[func]
        if set(self.stim_domain) != set(stimuli):
            raise ValueError(f"stim_domain: {func} takes the stimulus dimensions {', '.join(stimuli)}; "
                             f"given {', '.join(self.stim_domain)}")
        unknown = set(self.param_domain) - set(_PARAMETERS[func])
        if unknown:
            raise ValueError(f"param_domain: {', '.join(sorted(unknown))} not parameters of {func} "
                             f"(its parameters: {', '.join(_PARAMETERS[func])})")
        missing = [p for p in _PARAMETERS[func] if p not in self.param_domain and p not in _DEFAULTS[func]]
        if missing:
            raise ValueError(f"param_domain: {func} needs {', '.join(missing)}")
        outcome_values = list(self.outcome_domain.values())[0]
        if len(outcome_values) != 2:
            raise ValueError(f"outcome_domain: {func} has two outcomes; given {len(outcome_values)} values")

        if prior is not None and set(prior) - set(self.param_domain):
            raise ValueError("Mismatch between specified parameter domain and supplied prior.\n"
                             "You specified priors for the following parameters that do not appear in the "
                             f"parameter domain: {set(prior) - set(self.param_domain)}")

        # The posterior's axes: param_domain's order, then questplus's
        # defaults for the parameters it leaves out (one value each, so they
        # change nothing but are not reported).
        parameters = {k: v for k, v in self.param_domain.items()}
        self._fixed = {}
        for name in ("lapse_rate", "lower_asymptote", "slope"):
            if name in _DEFAULTS[func] and name not in parameters:
                parameters[name] = np.atleast_1d(_DEFAULTS[func][name])
                self._fixed[name] = _DEFAULTS[func][name]
        self._shape = tuple(len(v) for v in self.param_domain.values())
        self._stimuli = stimuli
        self._stim_shape = tuple(len(self.stim_domain[s]) for s in stimuli)
        self._posterior = GridPosterior(
            _FUNCTIONS[(func, stim_scale)],
            parameters=parameters,
            stimuli={s: self.stim_domain[s] for s in stimuli},
            outcomes=[str(v) for v in outcome_values],
            prior=None if prior is None else {k: np.atleast_1d(v) for k, v in prior.items()},
            # questplus takes numpy's argmin: the exact minimum.
            tie_tolerance=0.0)
        self.prior = self.posterior

        self.stim_selection = stim_selection_method
        if self.stim_selection == 'min_n_entropy':
            if len(stimuli) != 1:
                raise ValueError("min_n_entropy: one stimulus dimension only (as questplus)")
            options = dict(stim_selection_options or {})
            options.setdefault('n', _DEFAULT_N)
            options.setdefault('max_consecutive_reps', _DEFAULT_MAX_CONSECUTIVE_REPS)
            options.setdefault('random_seed', _DEFAULT_RANDOM_SEED)
            self.stim_selection_options = options
            self._rng = np.random.RandomState(seed=options['random_seed'])
        else:
            self.stim_selection_options = stim_selection_options
            self._rng = None

        self.param_estimation_method = param_estimation_method
        self.resp_history = list()
        self.stim_history = list()
        self.entropy = np.nan

    @property
    def grid_posterior(self) -> GridPosterior:
        """catra's own: the GridPosterior underneath, for SDs, quantiles and credible intervals."""
        return self._posterior

    @property
    def posterior(self) -> np.ndarray:
        """The normalised posterior, one axis per param_domain entry in its order."""
        return self._posterior.posterior.reshape(self._shape)

    def update(self, *, stim: dict, outcome: dict) -> None:
        """Inform QUEST+ of the outcome of the stimulus shown, and update the posterior."""
        wanted = list(self._fixed) + self._stimuli
        if set(stim) != set(self._stimuli) and set(stim) != set(wanted):
            raise ValueError(f"stim: needs exactly {', '.join(self._stimuli)}; given {', '.join(stim)}")
        for name, value in stim.items():
            # questplus selects the likelihood by exact label (xarray's sel).
            domain = self.stim_domain[name] if name in self.stim_domain else np.atleast_1d(self._fixed[name])
            if not np.any(domain == value):
                raise ValueError(f"stim: {name} = {value!r} is not in the domain")
        (outcome_name, outcome_values), = self.outcome_domain.items()
        if set(outcome) != {outcome_name}:
            raise ValueError(f"outcome: needs exactly {outcome_name!r}; given {', '.join(map(repr, outcome))}")
        matches = [k for k, v in enumerate(outcome_values) if v == outcome[outcome_name]]
        if not matches:
            raise ValueError(f"outcome: {outcome[outcome_name]!r} is not one of "
                             f"{', '.join(map(repr, outcome_values.tolist()))}")
        self._posterior.update({s: float(stim[s]) for s in self._stimuli}, matches[0])
        self.stim_history.append(stim)
        self.resp_history.append(outcome)

    def _stim_at(self, index: int) -> dict:
        # As questplus: the parameters it fixed at its defaults are
        # coordinates of its expected-entropy array too, so they come with
        # the stimulus (and update() takes them back).
        per_dim = np.unravel_index(index, self._stim_shape)
        stim = dict(self._fixed)
        stim.update({s: _item(self.stim_domain[s][i]) for s, i in zip(self._stimuli, per_dim)})
        return stim

    @property
    def next_stim(self) -> dict:
        """The stimulus to present next (by ``stim_selection``)."""
        if self.stim_selection == 'min_entropy':
            choice = self._posterior.next()
            self.entropy = choice.expected_entropy
            return self._stim_at(choice.index)
        # min_n_entropy, as questplus: one of the n least expected entropies
        # at random, drawn again while it repeats the last
        # max_consecutive_reps stimuli.
        expected = self._posterior.expected_entropies()
        indices = np.unravel_index(expected.argsort(), expected.shape)[0]
        indices = indices[:self.stim_selection_options['n']]
        while True:
            stim = self._stim_at(int(self._rng.choice(indices)))
            max_reps = self.stim_selection_options['max_consecutive_reps']
            if len(self.stim_history) < 2:
                break
            elif all([stim == prev_stim for prev_stim in self.stim_history[-max_reps:]]):
                continue
            else:
                break
        return stim

    @property
    def param_estimate(self) -> dict:
        """The parameter estimates by ``param_estimation_method``, by parameter name."""
        if self.param_estimation_method == 'mean':
            return {name: self._posterior.mean(name) for name in self.param_domain}
        # The joint mode: the first maximum in row-major order, as numpy's argmax.
        post = self.posterior
        index = np.unravel_index(post.argmax(), post.shape)
        return {name: _item(self.param_domain[name][i]) for name, i in zip(self.param_domain, index)}

    @property
    def marginal_posterior(self) -> dict:
        """The marginal posterior of each parameter over its domain values, by name."""
        return {name: self._posterior.marginal(name) for name in self.param_domain}
