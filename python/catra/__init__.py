"""catra's adaptive psychophysics planner, from Python.

Two levels:

* ``catra.QuestPlus``: QUEST+ (Watson 2017) used the way the ``questplus``
  package is used (``next_stim``, ``update``, ``param_estimate``,
  ``marginal_posterior``), so that a PsychoPy experiment written for
  ``questplus`` runs on catra by changing its import;
* ``catra.GridPosterior``: the grid posterior itself (planner/grid_posterior.h):
  any built-in psychometric function (``catra.psychometric_names()``), any
  number of stimulus and parameter dimensions, priors, the psi-marginal method
  (``marginalise``), means, SDs, quantiles, credible intervals and expected
  entropies as NumPy arrays.

``catra.__version__`` is the ``git describe`` of the build, as ``catra
--version`` prints it.
"""

from catra._planner import GridPosterior, StimulusChoice, psychometric_names, __version__
from catra.questplus import QuestPlus

__all__ = ["GridPosterior", "StimulusChoice", "QuestPlus", "psychometric_names", "__version__"]
