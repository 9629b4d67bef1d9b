"""The committed seen/unseen splits and their geometry hashes (``splits.json``).

``python -m dart_drake.models.objects.splits --write`` regenerates the file; the
test suite recomputes every hash and fails if generation changed silently (change
the generators on purpose, then rewrite the file and say so in the commit).
"""

from __future__ import annotations

import argparse
import json
from importlib import resources
from pathlib import Path

from dart_drake.models.objects.registry import (
    all_instances,
    categories,
    family_model,
    geometry_hash,
    instance_params,
    parse_instance_id,
    split_counts,
)

SPLITS_FILE = "splits.json"
VERSION = 1


def unseen_feature(instance_id: str) -> str | None:
    """The unseen shape feature an instance was drawn with (None for seen ones)."""
    category, split, index = parse_instance_id(instance_id)
    if split == "seen":
        return None
    features = family_model(category).unseen_features
    return features[index % len(features)]


def compute_splits() -> dict:
    instances = {}
    for iid in all_instances():
        category = parse_instance_id(iid)[0]
        instances[iid] = {
            "sha256": geometry_hash(iid),
            "in_seen_region": bool(family_model(category).in_seen_region(instance_params(iid))),
            "unseen_feature": unseen_feature(iid),
        }
    return {"version": VERSION,
            "hash": "sha256 of the instance's SDFormat text (primitive geometry only)",
            "counts": {c: {"seen": split_counts(c)[0], "unseen": split_counts(c)[1]}
                       for c in categories()},
            "instances": instances}


def load_splits() -> dict:
    """The committed ``splits.json`` (from package data)."""
    text = resources.files("dart_drake.models.objects").joinpath(SPLITS_FILE).read_text()
    return json.loads(text)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--write", action="store_true",
                        help="rewrite splits.json next to this module")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if the committed file differs from a fresh computation")
    args = parser.parse_args(argv)
    fresh = compute_splits()
    if args.write:
        path = Path(__file__).with_name(SPLITS_FILE)
        path.write_text(json.dumps(fresh, indent=1, sort_keys=True) + "\n")
        print(f"wrote {path} ({len(fresh['instances'])} instances)")
    if args.check:
        same = load_splits() == fresh
        print("splits.json is up to date" if same else "splits.json differs")
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
