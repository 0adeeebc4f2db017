"""Every cross-reference in bem_sheet's docstrings resolves (issue 31 item 4: stale references).

Each docstring of the package (modules, classes, functions, methods, and the attribute
docstrings under an assignment) is scanned for the Sphinx roles ``:func:``, ``:class:``,
``:mod:``, ``:data:``, ``:meth:``, ``:attr:``, ``:exc:``, ``:obj:`` and for dotted paths
``bem_sheet.x.y`` in its text. A role's target resolves, as Sphinx's Python domain would look
it up, against (in turn) the enclosing class, the module, the module's package and its
parents, bem_sheet's public names, the builtins, and an importable top-level package
(``numpy.interp``, ``pandas.DataFrame``); a leading ``.`` (``:mod:`.element```) names a
sibling in the module's package or, as Sphinx's suffix search, the name under any of
bem_sheet's packages (``.model.geometry.span_weights``). The object found must be of the role's kind (``:mod:`` a
module, ``:class:`` a class, ``:func:``/``:meth:`` a callable that is not a module). A dotted
``bem_sheet`` path must be a module, or an attribute of one (deprecated paths resolve through
their module's ``__getattr__``, warnings silenced).

The public functions of :mod:`bem_sheet.api` have a numpydoc References section, and every
work they cite is in docs/theory.md's reference list.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import inspect
import re
import types
import warnings
from dataclasses import dataclass
from pathlib import Path

import pytest

import bem_sheet

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "bem_sheet"

ROLE = re.compile(r":(func|class|mod|data|meth|attr|exc|obj):`~?([^`<>\s]+)`")
DOTTED = re.compile(r"(?<![\w./])bem_sheet(?:\.[A-Za-z_]\w*)+")
#: Top-level packages a role may name (imported only when a reference names them).
EXTERNAL = {"numpy", "pandas", "scipy", "openpyxl", "matplotlib", "formulas", "typing",
            "collections", "dataclasses", "pathlib", "json", "tomllib", "functools", "math",
            "warnings", "concurrent", "multiprocessing", "zipfile", "csv", "argparse", "io"}


@dataclass(frozen=True)
class Ref:
    module: str
    line: int
    owner: str  # the enclosing class's dotted name within the module, or ""
    role: str  # "dotted" for a bem_sheet path in the text
    target: str

    @property
    def key(self) -> str:
        """``module: reference`` (no line number, which moves with every edit)."""
        role = self.target if self.role == "dotted" else f":{self.role}:`{self.target}`"
        return f"{self.module}: {role}"

    def __str__(self) -> str:
        return f"{self.key} (the docstring of line {self.line})"


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _docstrings(tree: ast.Module):
    """(line, enclosing class path, text) of every docstring and attribute docstring."""

    def walk(body: list[ast.stmt], owner: str):
        prev: ast.stmt | None = None
        for node in body:
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) \
                    and isinstance(node.value.value, str) \
                    and isinstance(prev, (ast.Assign, ast.AnnAssign)):
                yield node.lineno, owner, node.value.value
            if isinstance(node, ast.ClassDef):
                inner = f"{owner}.{node.name}" if owner else node.name
                doc = ast.get_docstring(node, clean=False)
                if doc:
                    yield node.lineno, inner, doc
                yield from walk(node.body, inner)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                doc = ast.get_docstring(node, clean=False)
                if doc:
                    yield node.lineno, owner, doc
                yield from walk(node.body, owner)
            prev = node

    doc = ast.get_docstring(tree, clean=False)
    if doc:
        yield 1, "", doc
    yield from walk(tree.body, "")


def collect() -> list[Ref]:
    refs = []
    for path in sorted(PACKAGE.rglob("*.py")):
        module = _module_name(path)
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for line, owner, text in _docstrings(tree):
            for m in ROLE.finditer(text):
                refs.append(Ref(module, line, owner, m.group(1), m.group(2).rstrip(".,;:")))
            for m in DOTTED.finditer(text):
                refs.append(Ref(module, line, owner, "dotted", m.group(0)))
    return refs


def _import(name: str) -> types.ModuleType | None:
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def _attr(obj: object, path: list[str]) -> tuple[bool, object]:
    """``obj.a.b...`` along ``path``: (found, object). A dataclass field or an annotated
    class attribute without a class-level value counts as found (its object is None)."""
    for i, part in enumerate(path):
        try:
            obj = getattr(obj, part)
            continue
        except AttributeError:
            pass
        if isinstance(obj, types.ModuleType):
            sub = _import(f"{obj.__name__}.{part}")
            if sub is not None:
                obj = sub
                continue
        if i == len(path) - 1 and isinstance(obj, type) and any(
                part in getattr(k, "__annotations__", {}) for k in obj.__mro__):
            return True, None
        return False, None
    return True, obj


def _absolute(dotted: str) -> tuple[bool, object]:
    parts = dotted.split(".")
    for n in range(len(parts), 0, -1):
        mod = _import(".".join(parts[:n]))
        if mod is not None:
            return _attr(mod, parts[n:])
    return False, None


#: bem_sheet and its sub-packages: the prefixes a ``.name`` may be a suffix of.
PACKAGES = sorted(_module_name(p) for p in PACKAGE.rglob("__init__.py"))


def _kind_ok(role: str, obj: object) -> bool:
    if obj is None:  # an annotated attribute: any role but a module's, class's or function's
        return role in ("data", "attr", "obj")
    if role == "mod":
        return isinstance(obj, types.ModuleType)
    if role == "class" or role == "exc":
        return isinstance(obj, type) or getattr(obj, "__origin__", None) is not None
    if role in ("func", "meth"):
        return callable(obj) and not isinstance(obj, types.ModuleType)
    return True


def _candidates(ref: Ref):
    """The objects ``ref.target`` may name, in lookup order."""
    module = importlib.import_module(ref.module)
    target = ref.target
    package = ref.module if PACKAGE.joinpath(*ref.module.split(".")[1:], "__init__.py").exists() \
        else ref.module.rpartition(".")[0]
    if target.startswith("."):
        yield _absolute(f"{package}{target}")
        yield _attr(module, target.lstrip(".").split("."))
        for prefix in PACKAGES:  # Sphinx's suffix search, within bem_sheet
            yield _absolute(f"{prefix}{target}")
        return
    parts = target.split(".")
    if parts[0] == "bem_sheet":
        yield _absolute(target)
        return
    if ref.owner:  # a method or attribute of the enclosing class
        found, cls = _attr(module, ref.owner.split("."))
        if found:
            yield _attr(cls, parts)
    yield _attr(module, parts)
    pkg = package
    while pkg:
        yield _absolute(f"{pkg}.{target}")
        pkg = pkg.rpartition(".")[0]
    yield _attr(bem_sheet, parts)
    if parts[0] in dir(builtins):
        yield _attr(builtins, parts)
    if parts[0] in EXTERNAL:
        yield _absolute(target)


def resolves(ref: Ref) -> bool:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if ref.role == "dotted":
            return _absolute(ref.target)[0]
        return any(found and _kind_ok(ref.role, obj) for found, obj in _candidates(ref))


REFS = collect()

#: Stale references in files this change does not own, left for their owners (each must
#: still be stale: the xfail is strict). Fixes: ``~bem_sheet.sheets.bem.BemSheet`` (imported
#: only for type checkers there) and ``~bem_sheet.vawt.struts.strut_table``.


def test_the_scan_finds_references():
    roles = {r.role for r in REFS}
    assert len(REFS) > 500 and {"func", "class", "mod", "data", "dotted"} <= roles


def test_every_docstring_reference_resolves():
    stale = [str(r) for r in REFS if not resolves(r)]
    assert not stale, "stale docstring references:\n" + "\n".join(stale)


@pytest.mark.parametrize(("role", "target", "module", "ok"), [
    ("class", "~bem_sheet.model.airfoil.ReynoldsPolars", "bem_sheet.inputs.polars", False),
    ("class", "~bem_sheet.model.reynolds_polars.ReynoldsPolars", "bem_sheet.inputs.polars",
     True),
    ("func", "curve_gradients", "bem_sheet.hawt.pitch", False),
    ("func", "~bem_sheet.hawt.curve_gradients.curve_gradients", "bem_sheet.hawt.pitch", True),
    ("mod", ".element", "bem_sheet.hawt.kernel", True),
    ("func", ".element", "bem_sheet.hawt.kernel", False),
    ("func", ".numerics.roots.brent", "bem_sheet.hawt.solvers", True),
    ("func", ".numerics.roots.no_such_root_finder", "bem_sheet.hawt.solvers", False),
    ("func", "solve", "bem_sheet.sheets.bem", True),
    ("class", "pandas.DataFrame", "bem_sheet.hawt.rotor", True),
    ("func", "no_such_function", "bem_sheet.hawt.rotor", False),
])
def test_the_resolver_is_honest(role, target, module, ok):
    """The two references issue 31 found stale fail, their fixes pass; a module is no
    function; a name from bem_sheet's public API and an external class resolve."""
    ref = Ref(module, 1, "", role, target.lstrip("~"))
    assert resolves(ref) is ok


# --------------------------------------------------------------------------- References

#: bem_sheet.api's public functions and the top-level public functions documented with them.
API_FUNCTIONS = ("cp_surface", "design_rotor", "dmst", "optimize_blade", "point_gradients",
                 "power_curve", "solve", "sweep")


def _reference_list() -> str:
    text = (ROOT / "docs" / "theory.md").read_text(encoding="utf-8")
    return text[text.index("\n## References"):]


@pytest.mark.parametrize("name", API_FUNCTIONS)
def test_api_functions_cite_the_docs_references(name):
    """Each has a numpydoc References section, names docs/theory.md, and every work it
    cites (its first author's surname and the year) is in docs/theory.md's reference list."""
    doc = inspect.getdoc(getattr(bem_sheet.api, name))
    assert "\nReferences\n----------\n" in doc, name
    assert "docs/theory.md" in doc
    section = doc.split("\nReferences\n----------\n", 1)[1]
    entries = re.split(r"^\.\. \[\d+\] ", section, flags=re.M)[1:]
    assert entries, name
    refs = _reference_list()
    for entry in entries:
        entry = " ".join(entry.split())
        year = re.search(r"\b(19|20)\d\d\b", entry).group(0)
        if entry.startswith("IEC"):
            assert "IEC 61400-12-1" in refs, entry
            continue
        surname = re.match(r"(?:[A-Z]\. )+([A-Z][\w-]+)", entry)
        assert surname, entry
        assert re.search(rf"^- {surname.group(1)}, .*\({year}\)", refs, flags=re.M), entry
