"""The documentation the repository carries: every citation of docs/theory.md resolves in
it, nothing cites a file outside the repository, the tutorial's commands run as written,
and no bem_sheet module is part of an import cycle."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "bem_sheet"


# --------------------------------------------------------------------------- import cycles


def _module_names() -> dict[str, tuple[Path, bool]]:
    mods = {}
    for f in PACKAGE.rglob("*.py"):
        parts = list(f.relative_to(ROOT).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        if is_pkg:
            parts = parts[:-1]
        mods[".".join(parts)] = (f, is_pkg)
    return mods


def import_graph() -> dict[str, set[str]]:
    """Module -> the bem_sheet modules it imports, at module level or inside functions
    (a lazy import runs the imported module all the same): ``import a.b``, ``from .a
    import b`` (b a module, or a name in a), relative imports resolved."""
    mods = _module_names()
    graph: dict[str, set[str]] = {}
    for name, (path, is_pkg) in mods.items():
        edges: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                edges.update(a.name for a in node.names if a.name in mods)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = base[:len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for a in node.names:
                    sub = f"{target}.{a.name}"
                    if sub in mods:
                        edges.add(sub)
                    elif target in mods:
                        edges.add(target)
        edges.discard(name)
        graph[name] = edges
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each a cycle."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_cycle_finder_finds_a_cycle():
    """The checker itself: a two-module and a three-module cycle are found, a chain is not."""
    assert import_cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c"]]
    assert import_cycles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_no_bem_sheet_module_is_in_an_import_cycle():
    graph = import_graph()
    assert "bem_sheet.inputs.vawt_case" in graph and "bem_sheet.vawt.keys" in graph["bem_sheet.inputs.vawt_case"]
    assert "bem_sheet.vawt.beans" in graph["bem_sheet.vawt.dmst"]  # the graph sees the edges
    assert import_cycles(graph) == []


# --------------------------------------------------------------------------- citations

THEORY = ROOT / "docs" / "theory.md"
#: Where citations live: the package, the README, the case templates and the reports.
CITING = [PACKAGE, ROOT / "README.md", ROOT / "templates", ROOT / "reports"]
CITING_SUFFIXES = {".py", ".md", ".toml", ".html", ".csv"}
#: One equation label: Swift's 5.8 and 7.1.a, Beans' 31 and 35a, this project's G4, D7a, S1.
LABEL = r"[A-Z]?\d+(?:\.\d+)*(?:\.[a-z]|[a-z])?"
#: "eq. 5.8", "eqs 5.10 and 5.11", "eqs (39)-(43)", "eqs 2.1, 2.2, 5.2-5.16", "equations (31), (38)"
EQ_CITATION = re.compile(
    rf"\b(?:eqs?\.\s*|eqs?\s+|eqns?\.?\s+|equations?\s+(?=\())"
    rf"(\(?{LABEL}\)?(?:\s*(?:,|-|and)\s*\(?{LABEL}\)?)*)(?![\w.]*\w)",
    re.IGNORECASE)
#: The bracketed labels of the sheets' column headers: "[5.8]", "[G4]", "[D6, D7]", "[E&S 2.106]"
SHEET_LABEL = r"(?:[GDS]\d{1,2}[a-z]?|[2-7]\.[1-9]\d{0,2}(?:\.[a-z])?)"
BRACKET_CITATION = re.compile(rf"\[(?:E&S )?({SHEET_LABEL}(?:, {SHEET_LABEL})*)(?: with [a-z ]+)?\]")
SECTION_CITATION = re.compile(r"docs/theory\.md,? sections? (\d+(?:(?:, | and |-)\d+)*)")


def _citing_files() -> list[Path]:
    out = []
    for place in CITING:
        if place.is_file():
            out.append(place)
        elif place.is_dir():
            out.extend(p for p in sorted(place.rglob("*")) if p.is_file()
                       and p.suffix in CITING_SUFFIXES and "__pycache__" not in p.parts)
    return out


def _flat(text: str) -> str:
    """Line breaks (and a comment's or docstring's continuation marks) as single spaces, so
    that a citation broken over two lines reads as one."""
    return re.sub(r"\s*\n\s*(?:#+\s*|\"\s*)?", " ", text)


def theory_sections() -> set[int]:
    return {int(m) for m in re.findall(r"^## (\d+)\. ", THEORY.read_text(encoding="utf-8"),
                                       re.MULTILINE)}


def theory_labels() -> set[str]:
    """Every label docs/theory.md defines: the tokens in parentheses, e.g. "(5.8)", "(G4)",
    "(E&S 2.106)", "(Manwell 3.105, 3.106)"."""
    labels = set()
    for inside in re.findall(r"\(([^()\n]*)\)", THEORY.read_text(encoding="utf-8")):
        labels.update(t for t in re.split(r"[\s,]+", inside) if re.fullmatch(LABEL, t))
    return labels


def _labels(group: str) -> list[str]:
    """The labels of one citation; of a range its two ends ("5.2-5.16": 5.2 and 5.16)."""
    return [t.strip("()") for t in re.split(r"\s*(?:,|-|and)\s*", group) if t.strip("()")]


def cited() -> tuple[dict[str, list[str]], dict[int, list[str]]]:
    """(equation label -> where, section number -> where) over every citing file."""
    labels: dict[str, list[str]] = {}
    sections: dict[int, list[str]] = {}
    for path in _citing_files():
        text = _flat(path.read_text(encoding="utf-8", errors="replace"))
        text = re.sub(r"data:[\w/+.-]+;base64,[\w+/=]+", "", text)  # the reports' inline PNGs
        where = str(path.relative_to(ROOT))
        for m in EQ_CITATION.finditer(text):
            for lab in _labels(m.group(1)):
                labels.setdefault(lab, []).append(where)
        for m in BRACKET_CITATION.finditer(text):
            for lab in _labels(m.group(1)):
                labels.setdefault(lab, []).append(where)
        for m in SECTION_CITATION.finditer(text):
            nums = [int(n) for n in re.split(r", | and |-", m.group(1))]
            for n in nums:
                sections.setdefault(n, []).append(where)
    return labels, sections


def test_the_citation_scanner_reads_every_form():
    """The patterns themselves, on the forms the code uses (a scanner that found nothing would
    pass every file)."""
    text = _flat("eqs 5.10 and 5.11; Beans' eqs (39)-(43), eq. 35a, 35b; eqs 2.1, 2.2, "
                 "5.2-5.16, 7.1, 7.1.a; equations (31), (38); eqs G1-G8 and\n    # eq. D7b")
    found = [lab for m in EQ_CITATION.finditer(text) for lab in _labels(m.group(1))]
    assert found == ["5.10", "5.11", "39", "43", "35a", "35b", "2.1", "2.2", "5.2", "5.16",
                     "7.1", "7.1.a", "31", "38", "G1", "G8", "D7b"], found
    text = 'x [5.8] "[E&S 2.106]" [G4 with hub and tip] [D6, D7] [0.5, 10] [7.0] [0] [2]'
    found = [lab for m in BRACKET_CITATION.finditer(text) for lab in _labels(m.group(1))]
    assert found == ["5.8", "2.106", "G4", "D6", "D7"], found
    m = SECTION_CITATION.search(_flat("(docs/theory.md\nsection 7; CCBlade)"))
    assert m and m.group(1) == "7"
    assert [m.group(1) for m in SECTION_CITATION.finditer(
        "docs/theory.md sections 1 and 3; docs/theory.md sections 1-3")] == ["1 and 3", "1-3"]


def test_every_cited_section_and_equation_is_in_docs_theory():
    labels, sections = cited()
    assert len(labels) > 70 and {"5.8", "7.1.a", "G10", "D11", "53", "2.106"} <= set(labels)
    assert {1, 3, 7, 8} <= set(sections)
    have_sections, have_labels = theory_sections(), theory_labels()
    assert have_sections >= set(range(1, 9))
    missing_sections = {n: w[:3] for n, w in sections.items() if n not in have_sections}
    assert not missing_sections, missing_sections
    missing = {lab: sorted(set(w))[:3] for lab, w in labels.items() if lab not in have_labels}
    assert not missing, missing


def test_nothing_cites_a_file_outside_the_repository():
    """The repository is self-contained: no ../shared path and no equations.md (the reference
    outside it that docs/theory.md replaces) in the package, README, templates, reports or docs."""
    docs = sorted((ROOT / "docs").glob("*.md"))
    assert THEORY in docs
    bad = []
    for path in _citing_files() + docs:
        text = path.read_text(encoding="utf-8", errors="replace")
        for needle in ("../shared", "shared/reference", "shared/seeds", "equations.md"):
            if needle in text:
                bad.append(f"{path.relative_to(ROOT)}: {needle}")
    for path in sorted((ROOT / "tests").glob("*.py")):  # tests may read ../shared data, not cite it
        if "equations.md" in path.read_text(encoding="utf-8") and path.name != "test_docs.py":
            bad.append(f"{path.relative_to(ROOT)}: equations.md")
    assert not bad, bad


# --------------------------------------------------------------------------- the tutorial

TUTORIAL = ROOT / "docs" / "tutorial.md"
BLOCK = re.compile(r"^```(sh|python)\n(.*?)^```", re.MULTILINE | re.DOTALL)


def tutorial_blocks() -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in BLOCK.finditer(TUTORIAL.read_text(encoding="utf-8"))]


def test_the_tutorial_runs_as_written(tmp_path, monkeypatch):
    """Every sh and python block of docs/tutorial.md, in order, in one empty folder: the
    shell blocks with ``bem-sheet`` on PATH (a shim running this checkout's CLI), the python
    blocks in one namespace (as a reader would paste them into one session). Each block must
    succeed; the python blocks assert the numbers the text states."""
    blocks = tutorial_blocks()
    kinds = [k for k, _ in blocks]
    assert kinds.count("sh") >= 6 and kinds.count("python") >= 5, kinds
    text = "\n".join(code for _, code in blocks)
    for command in ("solve", "workbook", "sweep", "power-curve", "assignment", "grade"):
        assert f"bem-sheet {command} " in text, command
    work = tmp_path / "work"
    work.mkdir()
    shim = tmp_path / "bin" / "bem-sheet"
    shim.parent.mkdir()
    shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" -m bem_sheet.cli "$@"\n')
    shim.chmod(0o755)
    env = dict(os.environ, PATH=f"{shim.parent}{os.pathsep}{os.environ.get('PATH', '')}",
               PYTHONPATH=str(ROOT))
    monkeypatch.chdir(work)
    namespace: dict[str, object] = {"__name__": "__tutorial__"}
    for i, (kind, code) in enumerate(blocks):
        if kind == "sh":
            run = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=work, env=env,
                                 capture_output=True, text=True, timeout=600)
            assert run.returncode == 0, (i, code, run.stdout[-2000:], run.stderr[-2000:])
        else:
            exec(compile(code, f"tutorial block {i}", "exec"), namespace)
    for name in ("example1.xlsx", "cp_tsr.csv", "nrel5mw_curve.json", "grades.xlsx",
                 "class/manifest.json", "class/students/s01.xlsx", "class/keys/s03_key.xlsx"):
        assert (work / name).is_file(), name


# --------------------------------------------------------------------------- package files


def test_license_changelog_and_py_typed_ship():
    """LICENSE is the MIT text pyproject declares; py.typed sits in the package (hatch packs
    the whole bem_sheet folder into the wheel); the sdist carries docs/ (this module reads
    it), the changelog and the licence."""
    import tomllib

    meta = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert meta["project"]["license"] == {"text": "MIT"}
    lic = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert lic.startswith("MIT License") and "bem_sheet developers" in lic
    assert "THE SOFTWARE IS PROVIDED \"AS IS\"" in lic
    assert (PACKAGE / "py.typed").is_file()
    assert "bem_sheet" in meta["tool"]["hatch"]["build"]["targets"]["wheel"]["packages"]
    sdist = meta["tool"]["hatch"]["build"]["targets"]["sdist"]["include"]
    assert {"docs", "LICENSE", "CHANGELOG.md", "bem_sheet"} <= set(sdist)
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert changelog.startswith("# Changelog") and meta["project"]["version"] in changelog
