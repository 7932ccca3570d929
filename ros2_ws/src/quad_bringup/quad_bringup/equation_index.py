"""The equation -> code index: every thesis equation, theorem, remark, table and figure the code cites.

``quad equations`` reads the docstrings and comments of every package module (the five
``ros2_ws/src/<package>/<package>/`` trees; tests excluded), collects each citation and
writes ``docs/equations.md``: for each reference, the modules, classes and functions
whose docstring or body comments cite it. ``quad equations --check`` writes nothing and
exits 1 when the committed file is not what the code gives (``tests/test_equation_index.py``
runs that check, so the index stays current).

What counts as a citation (numbers are the thesis's, chapters 4-7)
    - an equation number in parentheses, ``(6.61)``, and a range ``(6.45)-(6.47)`` (every
      number of the range); ``eq. 4.44``, ``eqs. (4.36)``, ``equation (4.41)``;
    - ``Theorem 6.4.2``, ``Lemma``, ``Corollary``, ``Proposition``, ``Definition``,
      ``Assumption``, ``Remark 3``, ``Table 5.2``, ``Fig. 6.14`` / ``Figure``, and plurals
      listing several (``Remarks 4 and 6``, ``Theorems 7.1-7.4``: both ends).

A citation is attributed to the innermost class or function containing it (its docstring,
or a comment in its body), else to the module. Chapters outside 4-7 and ``x.0`` are not
equation numbers (``(0.5)``, ``(5.0)`` are values).
"""

from __future__ import annotations

import argparse
import ast
import io
import re
import sys
import tokenize
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

PACKAGES = ("quad_msgs_py", "quad_sim", "quad_fdd", "quad_control", "quad_bringup")
#: This module: its docstrings show the citation syntax, they cite nothing.
SELF = "quad_bringup.equation_index"
CHAPTERS = range(4, 8)
#: Longest equation range expanded number by number; a wider "(a.b)-(a.c)" is kept as its two ends.
MAX_RANGE = 20
KINDS = ("Theorem", "Lemma", "Corollary", "Proposition", "Definition", "Assumption", "Remark", "Table", "Figure")

_EQ_NUMBER = r"([4-7])\.(\d{1,3})"
_EQ_RANGE = re.compile(rf"\({_EQ_NUMBER}\)\s*(?:-|–|to)\s*\({_EQ_NUMBER}\)")
_EQ_PAREN = re.compile(rf"\({_EQ_NUMBER}\)")
_EQ_WORD = re.compile(rf"\b(?:eqs?\.|equations?)\s*\(?{_EQ_NUMBER}\b", re.IGNORECASE)
_NUMBER = r"\d+(?:\.\d+)*"
_NAMED = re.compile(
    rf"\b(Theorem|Lemma|Corollary|Proposition|Definition|Assumption|Remark|Table|Fig\.|Figure)s?\s+({_NUMBER}(?:\s*(?:,|/|-|–|and|&)\s*{_NUMBER})*)"
)


@dataclass(frozen=True, order=True)
class Reference:
    """One thesis reference: ``kind`` is ``"Equation"`` or one of :data:`KINDS`; ``number`` its parts, e.g. (6, 61)."""

    kind: str
    number: tuple[int, ...]

    def label(self) -> str:
        """``(6.61)`` for an equation, else e.g. ``Theorem 6.4.2``."""
        text = ".".join(map(str, self.number))
        return f"({text})" if self.kind == "Equation" else f"{self.kind} {text}"


def citations(text: str) -> set[Reference]:
    """Every reference cited in `text` (a docstring or a comment)."""
    found: set[Reference] = set()
    for m in _EQ_RANGE.finditer(text):
        c1, n1, c2, n2 = (int(g) for g in m.groups())
        if c1 == c2 and 0 < n1 < n2 <= n1 + MAX_RANGE:
            found.update(Reference("Equation", (c1, n)) for n in range(n1, n2 + 1))
    for pattern in (_EQ_PAREN, _EQ_WORD):
        for m in pattern.finditer(text):
            chapter, number = int(m.group(1)), int(m.group(2))
            if chapter in CHAPTERS and number > 0:
                found.add(Reference("Equation", (chapter, number)))
    for m in _NAMED.finditer(text):
        kind = "Figure" if m.group(1) == "Fig." else m.group(1)
        for number in re.findall(_NUMBER, m.group(2)):
            found.add(Reference(kind, tuple(int(p) for p in number.split("."))))
    return found


def _owners(tree: ast.Module, module: str) -> list[tuple[int, int, str]]:
    """(first line, last line, dotted name) of every class and function, outermost first."""
    spans: list[tuple[int, int, str]] = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}.{child.name}"
                spans.append((child.lineno, child.end_lineno or child.lineno, name))
                visit(child, name)
            else:
                visit(child, prefix)

    visit(tree, module)
    return spans


def module_citations(source: str, module: str) -> dict[Reference, set[str]]:
    """{reference: dotted names citing it} of one module's source (docstrings and comments)."""
    tree = ast.parse(source)
    out: dict[Reference, set[str]] = {}

    def add(text: str, owner: str) -> None:
        for ref in citations(text):
            out.setdefault(ref, set()).add(owner)

    add(ast.get_docstring(tree) or "", module)
    owners = _owners(tree, module)
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            docstring = ast.get_docstring(node)
            if docstring:
                line = node.lineno
                add(docstring, max((s for s in owners if s[0] == line), key=lambda s: len(s[2]))[2])
    for token in tokenize.generate_tokens(io.StringIO(source).readline):
        if token.type == tokenize.COMMENT:
            line = token.start[0]
            inside = [name for first, last, name in owners if first <= line <= last]
            add(token.string, max(inside, key=len) if inside else module)
    return out


def package_modules(src: Path) -> Iterable[tuple[str, Path]]:
    """(dotted module name, path) of every package module under `src` (``ros2_ws/src``), sorted; tests excluded."""
    for package in PACKAGES:
        root = src / package / package
        for path in sorted(root.rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            module = ".".join(path.relative_to(src / package).with_suffix("").parts).removesuffix(".__init__")
            if module != SELF:
                yield module, path


def build_index(src: Path) -> dict[Reference, tuple[str, ...]]:
    """{reference: sorted dotted names citing it} over every package module under `src`."""
    index: dict[Reference, set[str]] = {}
    for module, path in package_modules(src):
        for ref, owners in module_citations(path.read_text(encoding="utf-8"), module).items():
            index.setdefault(ref, set()).update(owners)
    return {ref: tuple(sorted(owners)) for ref, owners in sorted(index.items())}


def render(index: Mapping[Reference, Sequence[str]]) -> str:
    """``docs/equations.md``: one table of equations, one of the other references (kind, then number)."""
    lines = [
        "# Thesis equations and theorems -> code",
        "",
        "Generated by `quad equations` from the citations in the docstrings and comments of the",
        "package code (`ros2_ws/src/<package>/<package>/`, tests excluded; see",
        "`quad_bringup/equation_index.py` for what counts as a citation). Do not edit:",
        "`tests/test_equation_index.py` fails when this file is not what the code gives.",
        "Numbers are the thesis's (chapters 4-7); each row lists the modules, classes and",
        "functions citing the reference.",
        "",
    ]
    sections = (("Equations", ("Equation",)), ("Theorems, lemmas, remarks, tables and figures", KINDS))
    for title, kinds in sections:
        rows = [(ref, owners) for ref, owners in index.items() if ref.kind in kinds]
        rows.sort(key=lambda row: (kinds.index(row[0].kind), row[0].number))
        lines += [f"## {title}", "", "| Reference | Cited by |", "|---|---|"]
        lines += [f"| {ref.label()} | {', '.join(f'`{o}`' for o in owners)} |" for ref, owners in rows]
        lines.append("")
    return "\n".join(lines)


def default_src() -> Path:
    """``ros2_ws/src`` of the source tree this module is in."""
    return Path(__file__).resolve().parents[2]


def main(argv: Sequence[str] | None = None) -> int:
    """``quad equations [--check] [--out FILE]``: write (or check) the index; 0 current/written, 1 stale."""
    parser = argparse.ArgumentParser(prog="quad equations", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=default_src().parent.parent / "docs" / "equations.md", help="the index file (default docs/equations.md)")
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if the file is not what the code gives")
    args = parser.parse_args(argv)
    text = render(build_index(default_src()))
    if args.check:
        current = args.out.read_text(encoding="utf-8") if args.out.exists() else None
        if current != text:
            print(f"quad equations: {args.out} is stale (or missing); run `quad equations` and commit it", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text, encoding="utf-8")
    print(f"quad equations: wrote {args.out} ({sum(1 for _ in text.splitlines() if _.startswith('| ('))} equations)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
