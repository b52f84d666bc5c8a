"""Emit SymPy expressions as small numba kernels in plain ``.py`` modules.

Every kernel is written after common-subexpression elimination, with an
operation-count comment and a docstring listing its argument order, so that an
expression blow-up shows in the review diff.  Nothing here depends on the
clock or on hash order: the same SymPy version writes the same bytes (the
driver fixes ``PYTHONHASHSEED``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter


class _Printer(PythonCodePrinter):
    """Print ``math.sin(x)`` style code that numba compiles in nopython mode."""

    def _print_Rational(self, expr):
        return f"({expr.p}.0/{expr.q}.0)"

    def _print_Integer(self, expr):
        return f"{int(expr)}.0"

    def _print_Pow(self, expr, rational=False):
        base, exp = expr.as_base_exp()
        if exp.is_Integer and 1 < abs(int(exp)) <= 4:
            n = abs(int(exp))
            b = self.parenthesize(base, sp.printing.precedence.PRECEDENCE["Mul"] + 1)
            prod = "*".join([b] * n)
            return f"(1.0/({prod}))" if exp < 0 else f"({prod})"
        if exp == -1:
            return f"(1.0/{self.parenthesize(base, 100)})"
        return super()._print_Pow(expr, rational)


_PRINTER = _Printer({"fully_qualified_modules": True, "standard": "python3"})


def pycode(expr) -> str:
    return _PRINTER.doprint(expr)


@dataclass
class Arg:
    """One kernel argument: a float (``symbols`` a Symbol) or a 1-D float64 array."""

    name: str
    symbols: object
    doc: str

    @property
    def is_scalar(self) -> bool:
        return isinstance(self.symbols, sp.Symbol)

    def unpack(self, used) -> list[str]:
        if self.is_scalar:
            return [] if self.symbols.name == self.name else [f"    {self.symbols} = {self.name}"]
        return [f"    {s} = {self.name}[{i}]" for i, s in enumerate(self.symbols) if s in used]

    def describe(self) -> str:
        if self.is_scalar:
            return f"      {self.name}: float  ({self.doc})"
        names = ", ".join(map(str, self.symbols))
        return f"      {self.name}: float64[{len(self.symbols)}] = [{names}]  ({self.doc})"


@dataclass
class Kernel:
    """A kernel ``name(*args[, out])``.

    ``expr`` is a scalar (the kernel returns it), a Matrix (the kernel fills
    the caller's ``out`` of that shape, or of length n for an n x 1 matrix),
    or a list of equally shaped matrices (``out[k, i, j]``).
    """

    name: str
    doc: str
    args: list
    expr: object
    notes: list = field(default_factory=list)


def _targets(expr):
    """(flat expressions, out-index strings, shape text) of a kernel output."""
    if isinstance(expr, (list, tuple)):
        r, c = expr[0].shape
        idx = [f"out[{k}, {i}, {j}]" for k in range(len(expr)) for i in range(r) for j in range(c)]
        return [e for mat in expr for e in mat], idx, f"{len(expr)}, {r}, {c}"
    if isinstance(expr, sp.MatrixBase):
        r, c = expr.shape
        if c == 1:
            return list(expr), [f"out[{i}]" for i in range(r)], f"{r}"
        return list(expr), [f"out[{i}, {j}]" for i in range(r) for j in range(c)], f"{r}, {c}"
    return [sp.sympify(expr)], None, None


def emit_kernel(k: Kernel) -> str:
    exprs, targets, shape = _targets(k.expr)
    used = set().union(*[e.free_symbols for e in exprs])
    known = {s for a in k.args for s in ([a.symbols] if a.is_scalar else a.symbols)}
    if used - known:
        raise ValueError(f"kernel {k.name}: free symbols {sorted(map(str, used - known))} are not arguments")
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("t"), order="canonical")
    ops = sum(sp.count_ops(v) for _, v in repl) + sum(sp.count_ops(e) for e in reduced)

    argnames = [a.name for a in k.args] + (["out"] if targets else [])
    lines = ["", "", f"# Total ops: {ops}", "@nb.njit(cache=True, nogil=True)"]
    lines.append(f"def {k.name}({', '.join(argnames)}):")
    doc = [f'    """{k.doc}', "", "    Arguments, in order:"]
    doc += [a.describe() for a in k.args]
    doc.append(f"      out: float64[{shape}], filled in place" if targets else "    Returns a float.")
    for n in k.notes:
        doc.append("")
        doc.extend(("    " + s) if s else "" for s in n.splitlines())
    doc.append('    """')
    lines.extend(doc)
    for a in k.args:
        lines.extend(a.unpack(used))
    lines.extend(f"    {sym} = {pycode(val)}" for sym, val in repl)
    if targets:
        lines.extend(f"    {t} = {pycode(e)}" for t, e in zip(targets, reduced))
    else:
        lines.append(f"    return {pycode(reduced[0])}")
    return "\n".join(lines) + "\n"


def _const(name: str) -> str:
    return name.upper().replace(" ", "_").replace("-", "_")


def layout(params, state, points) -> dict:
    """Named vector layouts of one model, emitted as constants beside its kernels.

    params: [(field, unit)] in the order of the kernels' ``p`` vector (field
    names of the runtime parameter class); state: [(name, unit)] of the full
    hybrid state [angles, rates]; points: names of the rows of ``points``.
    Gives P_<FIELD>, X_<NAME> and PT_<NAME> index constants and the name,
    unit and size tuples, so the runtime never writes a literal index.
    """
    out = {
        "PARAM_FIELDS": tuple(f for f, _ in params),
        "PARAM_UNITS": tuple(u for _, u in params),
        "N_PARAMS": len(params),
        "STATE_NAMES": tuple(n for n, _ in state),
        "STATE_UNITS": tuple(u for _, u in state),
        "N_STATE": len(state),
        "N_DOF": len(state) // 2,
        "POINT_NAMES": tuple(points),
        "N_POINTS": len(points),
    }
    for prefix, names in (("P_", [f for f, _ in params]), ("X_", [n for n, _ in state]), ("PT_", list(points))):
        for i, name in enumerate(names):
            out[prefix + _const(name)] = i
    return out


def emit_module(script: str, title: str, kernels: list[Kernel], constants: dict | None = None) -> str:
    """Return the text of one generated module."""
    head = [
        f"# Generated by {script} (semifoot_gen). Do NOT edit by hand:",
        "# change the derive script and run `make derive`.",
        f'"""{title}"""',
        "",
        "import math  # noqa: F401",
        "",
        "import numba as nb",
    ]
    if constants:
        head += ["", "# Layouts (index constants: the runtime never writes a literal index)."]
        head += [f"{name} = {value!r}" for name, value in constants.items()]
    return "\n".join(head) + "\n" + "".join(emit_kernel(k) for k in kernels)
