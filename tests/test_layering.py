"""The layers of the project: the Mimesis Model knows no body, the bodies know no experiment,
the machinery knows no paper, and the two papers' folders know nothing of each other."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"mimesis": {"robot", "replication"}, "robot": {"replication"}}
#: Inside replication/: what each folder may not import. Beyond-the-paper work is built on
#: Huang's experiments (it mixes his primitives in his scenes), so it may import huang/; the
#: reader's book (front page, videos, figures to turn) shows both papers and may import all.
FOLDERS = {"pipeline": {"huang", "inamura", "beyond", "book"},
           "huang": {"inamura", "beyond", "book"}, "inamura": {"huang", "beyond", "book"},
           "beyond": {"inamura", "book"}, "book": set()}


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


def imported_folders(path):
    """The ``replication`` sub-packages a Python file imports (absolute imports)."""
    tree = ast.parse(path.read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module and n.level == 0}
    names |= {f"{n.module}.{a.name}" for n in ast.walk(tree)
              if isinstance(n, ast.ImportFrom) and n.module == "replication" for a in n.names}
    return {name.split(".")[1] for name in names
            if name.startswith("replication.") and len(name.split(".")) > 1}


@pytest.mark.parametrize("path", sorted(p.relative_to(ROOT) for folder in FOLDERS
                                        for p in (ROOT / "replication" / folder).rglob("*.py")),
                         ids=str)
def test_no_folder_of_replication_imports_one_it_must_not(path):
    folder = path.parts[1]
    assert not imported_folders(ROOT / path) & FOLDERS[folder], (
        f"{path} imports replication.{sorted(imported_folders(ROOT / path) & FOLDERS[folder])}")


def test_replication_holds_only_its_folders_and_its_command_line():
    """Every module of replication/ lies in one of the folders the rule above covers."""
    loose = sorted(p.name for p in (ROOT / "replication").glob("*.py"))
    folders = sorted(p.name for p in (ROOT / "replication").iterdir()
                     if p.is_dir() and p.name != "__pycache__")
    assert loose == ["__init__.py", "__main__.py"]
    assert folders == sorted(FOLDERS)


def test_the_folder_check_sees_imports(tmp_path):
    module = tmp_path / "m.py"
    module.write_text("import replication.huang.paper\nfrom replication import inamura\n"
                      "from replication.pipeline.cache import cached\nimport robot\n")
    assert imported_folders(module) == {"huang", "inamura", "pipeline"}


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
