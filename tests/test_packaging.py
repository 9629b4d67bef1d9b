"""pyproject lists every package explicitly (models/ and systems/ are mapped into
dart_drake); a new subpackage that is not listed would silently vanish from the wheel."""

import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
ROOTS = {"dart_drake": REPO / "dart_drake", "dart_drake.models": REPO / "models",
         "dart_drake.systems": REPO / "systems"}


def _packages_on_disk() -> set[str]:
    found = set()
    for prefix, root in ROOTS.items():
        for init in root.rglob("__init__.py"):
            rel = init.parent.relative_to(root)
            if prefix == "dart_drake" and rel.parts[:1] in (("models",), ("systems",)):
                continue
            found.add(".".join((prefix, *rel.parts)) if rel.parts else prefix)
    return found


def test_pyproject_lists_every_package():
    config = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert set(config["packages"]) == _packages_on_disk()
    assert config["package-dir"]["dart_drake.models"] == "models"
    assert config["package-dir"]["dart_drake.systems"] == "systems"


def test_results_holds_outputs_only():
    """Library code lives in the package (dart_drake/eval/...), CLIs in scripts/;
    results/ has no Python files (they would not ship in the wheel)."""
    assert sorted(str(p.relative_to(REPO)) for p in (REPO / "results").rglob("*.py")) == []
