"""The layers of the project: the Mimesis Model knows no body, the bodies know no experiment."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"mimesis": {"robot", "replication"}, "robot": {"replication"}}


def imported_packages(path):
    """Top-level names of every absolute import in a Python file."""
    tree = ast.parse(path.read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
    return {name.split(".")[0] for name in names}


@pytest.mark.parametrize("path", sorted(p.relative_to(ROOT) for package in FORBIDDEN
                                        for p in (ROOT / package).glob("*.py")), ids=str)
def test_no_module_imports_a_layer_above_it(path):
    package = path.parts[0]
    assert not imported_packages(ROOT / path) & FORBIDDEN[package], (
        f"{path} imports {sorted(imported_packages(ROOT / path) & FORBIDDEN[package])}")


def test_the_check_sees_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("import numpy as np\nfrom robot.icub import load_icub\nfrom .hmm import x\n")
    assert imported_packages(module) == {"numpy", "robot"}


@pytest.mark.parametrize("path", sorted(p.relative_to(ROOT)
                                        for p in (ROOT / "mimesis").glob("*.py")), ids=str)
def test_the_mimesis_model_holds_no_dataset_specifics(path):
    """No recorded body's joint names and no path into the repository in ``mimesis/``."""
    from robot.demonstrations import PRIMITIVES
    from robot.kinematics import ARM_JOINTS

    source = (ROOT / path).read_text()
    found = [name for name in (*ARM_JOINTS, *PRIMITIVES, "__file__") if name in source]
    assert not found, f"{path} names {found}: pass them in from robot/ or replication/"
