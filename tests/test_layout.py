"""The one-way data flow of docs/design.md, read from the source: each stage imports only the stages before it, and
nothing in the core imports the CLI, the file formats, the pictures, the data-set loaders or the benchmark harness."""

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).parents[1] / "src" / "topochannel"
BASE = ["errors", "_jit", "config"]  # what every stage may use
# The stages of design.md's table, in its order, then the closed loop's.
STAGES = ["scene", "boundary", "predicates", "geometry", "certificates", "kinetic", "region", "delaunay", "walls",
          "mesh", "partial", "transmission", "search", "events", "channel", "funnel", "corridor", "planner"]
LOOP = ["scenario", "synthetic", "sim"]
EDGES = {"cli", "cli_closed_loop", "formats", "plot", "datasets", "examples", "bench"}


def _imports(path: Path) -> set:
    """The top-level topochannel modules a file imports (relative or absolute, anywhere in the file); ``"*"`` for
    the whole package (``import topochannel``) or a module named at run time (``importlib``)."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    package = list(parts[:-1])  # the package the file is in, below topochannel
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)]
            elif node.module == "topochannel" or (node.module or "").startswith("topochannel."):
                names = node.module.split(".", 1)[1:] or [a.name for a in node.names]
                out.update(name.split(".")[0] for name in names)
                continue
            else:
                out.update("*" for a in node.names if node.module == "importlib" and a.name == "import_module")
                continue
            names = [node.module] if node.module else [a.name for a in node.names]
            out.update((base + name.split("."))[0] for name in names)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "topochannel" or a.name == "importlib":
                    out.add("*")
                elif a.name.startswith("topochannel."):
                    out.add(a.name.split(".")[1])
    return out


def _module_files(name: str) -> list:
    folder = PACKAGE / name
    return sorted(folder.rglob("*.py")) if folder.is_dir() else [PACKAGE / f"{name}.py"]


def test_each_stage_imports_only_the_stages_before_it():
    order = BASE + STAGES + LOOP
    for i, name in enumerate(order):
        allowed = set(order[:i]) | {name}
        for f in _module_files(name):
            wrong = _imports(f) - allowed
            assert not wrong, f"{f.relative_to(PACKAGE)} imports {sorted(wrong)}, which come after it"


def test_every_module_has_its_place():
    present = {p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    present |= {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert present == set(BASE + STAGES + LOOP) | EDGES


def test_the_stage_table_of_design_md_is_this_order():
    text = (PACKAGE.parents[1] / "docs" / "design.md").read_text(encoding="utf-8")
    table = text.split("## Data model and stages", 1)[1].split("\n\n", 2)[1]
    modules = re.findall(r"^\| [^|]+ \| `(\w+)\.py`", table, flags=re.M)
    assert modules == STAGES


def test_the_core_imports_no_edge():
    for name in BASE + STAGES + LOOP:
        for f in _module_files(name):
            assert not _imports(f) & EDGES, f"{f.relative_to(PACKAGE)} imports {sorted(_imports(f) & EDGES)}"
