"""Export procedural object instances as URDF + meshes folders other simulators load.

    python scripts/export_urdf.py laptop/seen/000 --out exported/
    python scripts/export_urdf.py toilet/seen/000 faucet/unseen/003 --out exported/ --check
    python scripts/export_urdf.py --test      # smoke: one instance per family, checked

Each instance goes to ``OUT/<id with '_'>/``: ``<name>.urdf``, ``meshes/`` (capsules as
OBJ) and ``dart_drake.json`` (family, functional joint and links, q_start/q_goal, grasp
point), which ``register_urdf_instance`` reads back (docs/objects.md, "URDF import and
export"). ``--check`` compares each export, read by yourdfpy and by Drake, with the
procedural model (joint type, axis, limits, damping, masses, link poses at 4 joint
positions) and exits 1 on a mismatch.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

TOLERANCE = 1e-12


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("instances", nargs="*", metavar="INSTANCE_ID",
                   help="procedural instance ids, e.g. laptop/seen/000")
    p.add_argument("--out", help="output folder (one sub-folder per instance); required "
                                 "unless --test")
    p.add_argument("--check", action="store_true",
                   help="round-trip check every export (yourdfpy and Drake vs the SDFormat)")
    p.add_argument("--test", action="store_true",
                   help="smoke: export and check <family>/seen/000 of every family into a "
                        "temporary folder")
    return p


def export_and_check(instance_ids: list[str], out: Path, check: bool) -> int:
    from dart_drake.models.objects.registry import model_name
    from dart_drake.models.objects.urdf_check import roundtrip
    from dart_drake.models.objects.urdf_export import export_urdf

    failures = 0
    for iid in instance_ids:
        t0 = time.perf_counter()
        path = export_urdf(iid, out / model_name(iid))
        line = f"{iid}: {path}"
        if check:
            r = roundtrip(iid, path)
            good = r.ok(TOLERANCE)
            failures += not good
            line += (f"  [{'ok' if good else 'MISMATCH'}: joint {r.joint_types[2]}, "
                     f"pose error {r.pose_error_drake:.1e} (Drake) "
                     f"{r.pose_error_yourdfpy:.1e} (yourdfpy), "
                     f"limits {r.limit_error:.1e}, masses {r.mass_error:.1e}]")
        print(f"{line}  ({time.perf_counter() - t0:.2f} s)")
    return 1 if failures else 0


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)  # (imports after parsing: --help answers at once)
    from dart_drake.models.objects.registry import categories, parse_instance_id

    if args.test:
        ids = args.instances or [f"{c}/seen/000" for c in categories()]
        with tempfile.TemporaryDirectory() as tmp:
            return export_and_check(ids, Path(tmp), check=True)
    if not args.instances:
        _parser().error("give at least one INSTANCE_ID (or --test)")
    if not args.out:
        _parser().error("--out is required (or use --test)")
    for iid in args.instances:
        try:
            parse_instance_id(iid)
        except ValueError as e:
            _parser().error(str(e))
    return export_and_check(args.instances, Path(args.out), args.check)


if __name__ == "__main__":
    sys.exit(main())
