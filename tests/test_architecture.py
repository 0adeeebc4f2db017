"""The architecture of docs/architecture.md, checked on the source: no module imports a
private (``_name``) name from another module of bem_sheet, and the model's tables of names
are the keys of the physics' tables. (The layers themselves are import-linter's contracts in
pyproject.toml, run by .ci/run.)"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "bem_sheet"

#: Known private imports across modules in files of other owners at the time of the layer
#: split (session 12), as (importing module, imported module, name). The lead empties this
#: list at merge; a new private import fails the test.
ALLOWED: set[tuple[str, str, str]] = set()


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported_module(node: ast.ImportFrom, importer: str, is_package: bool) -> str:
    """The absolute name of the module ``from ... import`` reads from."""
    if node.level == 0:
        return node.module or ""
    base = importer.split(".") if is_package else importer.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def private_imports() -> set[tuple[str, str, str]]:
    """(importing module, imported module, name) of every private name imported across
    modules of bem_sheet (``from bem_sheet.x import _y`` or its relative form)."""
    found = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        importer = module_name(path)
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            source = imported_module(node, importer, path.name == "__init__.py")
            if not source.startswith("bem_sheet") or source == importer:
                continue
            for alias in node.names:
                name = alias.name
                if name.startswith("_") and not (name.startswith("__") and name.endswith("__")):
                    found.add((importer, source, name))
    return found


def test_the_scan_sees_a_private_import():
    """The checker itself: a relative and an absolute private import are both found."""
    tree = ast.parse("from .charts import _col\nfrom bem_sheet.hawt.kernel import _aero\n")
    nodes = [n for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert imported_module(nodes[0], "bem_sheet.sheets.power", False) == "bem_sheet.sheets.charts"
    assert imported_module(nodes[1], "bem_sheet.cli", False) == "bem_sheet.hawt.kernel"
    assert imported_module(nodes[0], "bem_sheet.sheets", True) == "bem_sheet.sheets.charts"


def test_no_module_imports_a_private_name_of_another():
    found = private_imports()
    assert not ALLOWED - found, f"fixed, remove from ALLOWED: {sorted(ALLOWED - found)}"
    new = sorted(found - ALLOWED)
    assert not new, "private names imported across modules (make them public): " + ", ".join(
        f"{a} imports {c} from {b}" for a, b, c in new)


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_attributes() -> tuple[dict[str, set[str]], dict[str, set[str]], set[tuple[str, str]]]:
    """Private attributes across modules: (name -> modules that set it on an object not their
    own ``self``/``cls``, name -> modules that read or set it anywhere, (module, attribute)
    read off another bem_sheet module imported by name, as ``kernel._aero``)."""
    setters: dict[str, set[str]] = {}
    users: dict[str, set[str]] = {}
    off_modules: set[tuple[str, str]] = set()
    for path in sorted(PACKAGE.rglob("*.py")):
        mod = module_name(path)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        modules = set()  # names bound to bem_sheet modules here
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                src = imported_module(node, mod, path.name == "__init__.py")
                if src.startswith("bem_sheet"):
                    modules |= {a.asname or a.name for a in node.names
                                if (PACKAGE.parent / (src + "." + a.name).replace(".", "/")).with_suffix(".py").exists()
                                or (PACKAGE.parent / (src + "." + a.name).replace(".", "/") / "__init__.py").exists()}
            elif isinstance(node, ast.Import):
                modules |= {a.asname or a.name for a in node.names if a.name.startswith("bem_sheet")}
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and _private(node.attr):
                users.setdefault(node.attr, set()).add(mod)
                own = isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")
                if isinstance(node.ctx, ast.Store) and not own:
                    setters.setdefault(node.attr, set()).add(mod)
                if isinstance(node.value, ast.Name) and node.value.id in modules:
                    off_modules.add((mod, node.attr))
            elif (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                  and node.func.id in ("getattr", "setattr", "hasattr") and len(node.args) > 1
                  and isinstance(node.args[1], ast.Constant) and isinstance(node.args[1].value, str)
                  and _private(node.args[1].value)):
                users.setdefault(node.args[1].value, set()).add(mod)
                if node.func.id == "setattr":
                    setters.setdefault(node.args[1].value, set()).add(mod)
    return setters, users, off_modules


def library_private_attributes() -> set[str]:
    """The private attribute names openpyxl's own source uses (``._name``)."""
    import re

    import openpyxl

    root = Path(openpyxl.__file__).parent
    names: set[str] = set()
    for path in root.rglob("*.py"):
        names |= set(re.findall(r"\.(_[A-Za-z]\w*)", path.read_text(encoding="utf-8")))
    return names


def test_no_module_shares_a_private_attribute_with_another():
    """No private attribute stuck on an object by one module is read by another (as a
    workbook's ``_bem_sheet_template`` flag was: sheets.style now keeps a public weak set),
    and no module reads a private name off another bem_sheet module (``kernel._aero``).
    Attributes that openpyxl's own source uses (``cell._style``, ``anchor._from``: the
    layout pass works on openpyxl's objects as openpyxl does) are openpyxl's, not shared
    between bem_sheet's modules, and are not counted."""
    setters, users, off_modules = private_attributes()
    library = library_private_attributes()
    shared = {name: sorted(users[name] - mods) for name, mods in setters.items()
              if users[name] - mods and name not in library}
    assert shared == {}
    assert off_modules == set()


def test_the_attribute_scan_sees_a_shared_flag(tmp_path):
    """The checker itself: a flag set in one module and read in another is found."""
    pkg = tmp_path / "bem_sheet"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def mark(wb):\n    wb._flag = True\n")
    (pkg / "b.py").write_text("from . import a\n\ndef f(wb):\n    return getattr(wb, '_flag', 0), a._x\n")
    globals()["PACKAGE"], saved = pkg, PACKAGE
    try:
        setters, users, off = private_attributes()
    finally:
        globals()["PACKAGE"] = saved
    assert setters == {"_flag": {"bem_sheet.a"}}
    assert users["_flag"] == {"bem_sheet.a", "bem_sheet.b"}
    assert off == {("bem_sheet.b", "_x")}


def test_the_model_names_the_physics_models():
    """The model's tables of names are the keys of the physics' tables (one definition)."""
    from bem_sheet.hawt import element, stall_delay
    from bem_sheet.model import case

    assert tuple(element.HIGH_INDUCTION) == case.HIGH_INDUCTION
    assert stall_delay.MODELS == case.STALL_DELAY


def test_the_top_level_namespace_is_the_public_api():
    import bem_sheet

    shown = set(dir(bem_sheet))
    assert not shown & {"Any", "TYPE_CHECKING", "annotations", "importlib"}
    assert set(bem_sheet.__all__) <= shown
    assert all(not n.startswith("_") for n in shown - {"__version__"})


#: One idea per module (issue 31): at most this many lines a module and a function.
MAX_MODULE_LINES = 700
MAX_FUNCTION_LINES = 120
#: Modules longer on purpose, each saying why in its docstring.
LONG_MODULES = {"bem_sheet.hawt.element"}


def sizes() -> tuple[dict[str, int], dict[str, int]]:
    """Lines of each module, and of each function over MAX_FUNCTION_LINES (module:name)."""
    modules, functions = {}, {}
    for path in sorted(PACKAGE.rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        name = module_name(path)
        modules[name] = len(text.splitlines())
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    functions[f"{name}:{node.name}"] = n
    return modules, functions


def test_no_module_or_function_outgrows_one_idea():
    modules, functions = sizes()
    assert len(modules) > 100 and modules["bem_sheet.hawt.element"] > MAX_MODULE_LINES
    long = {m: n for m, n in modules.items() if n > MAX_MODULE_LINES and m not in LONG_MODULES}
    assert long == {}, f"modules over {MAX_MODULE_LINES} lines: {long}"
    assert functions == {}, f"functions over {MAX_FUNCTION_LINES} lines: {functions}"
    for m in LONG_MODULES:
        doc = ast.get_docstring(ast.parse((PACKAGE.parent / (m.replace(".", "/") + ".py"))
                                          .read_text(encoding="utf-8"))) or ""
        assert f"{MAX_MODULE_LINES} lines" in doc, m  # it says why it is longer


def test_importing_the_package_warns_of_nothing():
    """Every module imports without a DeprecationWarning: no module of bem_sheet reaches a
    renamed name by its old path (the old paths are for users, for one minor version)."""
    import subprocess
    import sys

    code = ("import importlib, pkgutil, bem_sheet\n"
            "for m in pkgutil.walk_packages(bem_sheet.__path__, 'bem_sheet.'):\n"
            "    if m.name.endswith('__main__'):\n"
            "        continue\n"
            "    importlib.import_module(m.name)\n")
    done = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code],
                          cwd=PACKAGE.parent, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
