"""The privileged scripted oracle (``dart_drake/oracle/``).

* ``controller``: :class:`Oracle`, the phase-machine controller, :func:`make_oracle` and
  :func:`oracle_for` (a family spec's ``oracle_factory`` or the stroke oracle);
* ``drawer``: the sliding variant ``SlideOracle`` and the drawer's stroke;
* ``params``: hand shapes, the ``Stroke`` record and the stroke builders the family
  specs name (``FamilySpec.oracle_strokes``);
* ``geometry``: rotations and the part's geometry read from the model;
* ``episode``: one oracle episode (:func:`run_episode`, :func:`run_env_episode`) and its
  :class:`EpisodeResult`;
* ``evaluation``: many episodes, success tables, shard merging.
"""

from dart_drake.oracle.controller import Oracle, make_oracle, oracle_for
from dart_drake.oracle.episode import (
    HORIZON,
    EpisodeResult,
    episode_pose,
    run_env_episode,
    run_episode,
)
from dart_drake.oracle.evaluation import (
    BACKENDS,
    EvalConfig,
    evaluate,
    markdown_table,
    merge_shards,
    missing_episodes,
    summarize,
)
from dart_drake.oracle.params import HAND_SHAPES, Stroke, hand_vector

__all__ = ["BACKENDS", "HAND_SHAPES", "HORIZON", "EpisodeResult", "EvalConfig", "Oracle",
           "Stroke", "episode_pose", "evaluate", "hand_vector", "make_oracle",
           "markdown_table", "merge_shards", "missing_episodes", "oracle_for",
           "run_env_episode",
           "run_episode", "summarize"]
