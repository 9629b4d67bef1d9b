"""The privileged scripted oracle (``dart_drake/oracle/``).

* ``controller``: :class:`Oracle`, the phase-machine controller, and :func:`make_oracle`;
* ``params``: hand shapes, the ``Stroke`` record and the stroke builders the family
  specs name (``FamilySpec.oracle_strokes``);
* ``geometry``: rotations and the part's geometry read from the model;
* ``episode``: one oracle episode (:func:`run_episode`, :func:`run_env_episode`) and its
  :class:`EpisodeResult`;
* ``evaluation``: many episodes, success tables, shard merging.
"""

from dart_drake.oracle.controller import Oracle, make_oracle
from dart_drake.oracle.episode import (
    HORIZON,
    EpisodeResult,
    episode_pose,
    make_episode_env,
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
           "Stroke", "episode_pose", "evaluate", "make_episode_env", "hand_vector", "make_oracle",
           "markdown_table", "merge_shards", "missing_episodes", "run_env_episode",
           "run_episode", "summarize"]
