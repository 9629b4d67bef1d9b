"""The names of the sub-folders of a committed ``results/train/dart_bootstrap_<family>/``
run that hold BC variants (each with its own README, config and evaluation records), in
the groups the results table and figures use (``dart_drake/eval/bootstrap_table.py``,
``dart_drake/eval/results_plot.py``). A new variant folder is added here.
"""

#: the part-feature folders that differ only in the number of oracle demos
DEMO_SERIES = ("part_feature", "part_more", "part_more2", "part_more3", "part_more4")
#: the same recipe with more BC updates, on a DEMO_SERIES folder's demos: ``*_long`` twice
#: (40000), ``*_long2`` four times (80000), ``*_long_seed1`` / ``*_long_seed2`` twice with
#: training seed 1 / 2
LONG_SERIES = ("part_more_long", "part_more_long2", "part_more_long_seed1",
               "part_more_long_seed2", "part_more4_long", "part_more4_long2",
               "part_more4_long_seed1")
#: ensembles of a family's committed BCs (``evaluate.py --checkpoint A B ...``, the mean
#: action; ``dart_drake/rl/ensemble.py``): ``eval_<name>.json`` and, on validation seeds,
#: ``val_<name>.json``
ENSEMBLE_DIR = "ensemble"
#: a LONG_SERIES recipe (``part_more_long``, ``part_more4_long``) with one other setting:
#: ``*_wide`` a wider, deeper actor and critic (``dart.hidden`` 512, ``dart.layers`` 4;
#: ``_seedN``: training seed N), ``*_noise3`` demos collected with action noise 0.3
#: instead of 0.1, ``*_dagger1`` one DAgger round labelled by a second expert,
#: ``*_wide_short`` the wide network at the DEMO_SERIES folder's 20000 updates, ``*_ema``
#: the named recipe with ``bootstrap.bc_ema`` 0.9999 (``bc_policy``: the weights' moving
#: average; ``bc_policy_raw``, where kept: the same run's last iterate; ``_seedN``: training
#: seed N), ``*_chunkH`` the named recipe with action chunks of H actions
#: (``dart.action_horizon``; ``bc_policy_mM``: one BC executing M actions of each chunk,
#: ``evaluate.py --action-exec M``; ``bc_policy_teK``: temporal ensembling with decay K;
#: ``*_chunk4_ensemble``: the chunk BCs of every training seed as one ensemble;
#: ``part_demos150_*``: 150 oracle demos per instance; ``*_obsnoise01``: with
#: ``bootstrap.bc_obs_noise`` 0.1; ``*_cosine``: ``bootstrap.bc_lr_schedule`` cosine;
#: ``part_more4_b512_*``: batch 512 for 20000 updates; ``*_lr6e-4``: actor and encoder
#: learning rates 6e-4)
SETTING_SERIES = ("part_more_wide", "part_more_wide_seed1", "part_more_wide_seed2",
                  "part_more_wide_seed3", "part_more_noise3", "part_more4_wide",
                  "part_more4_wide_seed1", "part_more_wide_dagger1", "part_more_wide_short",
                  "part_more_long_ema", "part_more_wide_seed1_ema", "part_more4_long_ema",
                  "part_more4_long_ema_seed1", "part_more4_long_chunk8",
                  "part_more4_long_chunk4", "part_more4_long_chunk4_seed1",
                  "part_more4_long_chunk4_seed2", "part_more4_long_chunk4_ensemble",
                  "part_more4_long2_chunk4", "part_more4_wide_chunk4", "part_more4_chunk4",
                  "part_demos150_long_chunk4",
                  "part_more4_long_chunk2", "part_more_wide_seed1_chunk4",
                  "part_more4_long_chunk4_obsnoise01",
                  "part_more4_long_chunk4_seed1_obsnoise01", "part_more4_b512_chunk4",
                  "part_more4_long_chunk4_cosine", "part_more4_long_chunk4_seed1_cosine",
                  "part_more_long_chunk4", "part_more4_long_chunk4_lr6e-4")
VARIANT_DIRS = ("dagger_chain", "bc_variants", "feedback_chain", "no_time", "mpo_part",
                *DEMO_SERIES, *LONG_SERIES, ENSEMBLE_DIR, *SETTING_SERIES)
