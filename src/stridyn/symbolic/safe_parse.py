"""Expression text from a user's table turned into sympy without running it.

``sympy.parse_expr`` and ``sympify`` are ``eval``: an entry ``__import__('os').system(...)`` runs. This
parser reads the text with ``ast.parse(text, mode="eval")`` (parsing builds a tree, it executes
nothing) and walks the tree allowing only numbers, the names it is given, ``+ - * / **``, parentheses
and calls of a fixed list of functions by name (:data:`FUNCTIONS`); it builds the sympy expression
itself, node by node, with the same operators sympy's parser would apply, so a table that parsed
before gives the same expression. Anything else (attributes, subscripts, lambdas, comprehensions,
strings, keywords, ``^``) is an :class:`~stridyn.errors.InputError` quoting the offending text.

Exact arithmetic is bounded: a numeric exponent beyond ±:data:`MAX_EXPONENT`, or an operation whose
exact rational result could exceed :data:`MAX_BITS` bits, is refused before it is computed, so
``9**9**9`` (or a chain of definitions squaring a number) is an error at once, not a hang.
"""

from __future__ import annotations

import ast
from collections.abc import Mapping

import sympy as sp

from stridyn.errors import InputError

#: Functions (and the one constant) a table may use, by name: name -> (sympy callable, arity).
FUNCTIONS: dict[str, tuple[object, int]] = {
    "sin": (sp.sin, 1), "cos": (sp.cos, 1), "tan": (sp.tan, 1), "asin": (sp.asin, 1), "acos": (sp.acos, 1),
    "atan": (sp.atan, 1), "atan2": (sp.atan2, 2), "sinh": (sp.sinh, 1), "cosh": (sp.cosh, 1),
    "tanh": (sp.tanh, 1), "sqrt": (sp.sqrt, 1), "exp": (sp.exp, 1), "log": (sp.log, 1), "Abs": (sp.Abs, 1),
    "sign": (sp.sign, 1),
}
CONSTANTS: dict[str, sp.Expr] = {"pi": sp.pi}
#: Largest magnitude of a numeric exponent (``x**1000`` is fine, ``9**(9**9)`` is not).
MAX_EXPONENT = 1000
#: Largest size [bits] of an exact rational's numerator or denominator that an operation may produce.
MAX_BITS = 10_000

_UNDEFINED = frozenset({sp.zoo, sp.nan, sp.oo, -sp.oo})
_BINARY = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_UNARY = {ast.UAdd: "+", ast.USub: "-"}
_ALLOWED = ("numbers, the table's symbols, + - * / ** and parentheses, pi and calls of "
            + ", ".join(sorted(FUNCTIONS)))


def parse(text: object, what: str, names: Mapping[str, sp.Expr]) -> sp.Expr:
    """``text`` as a sympy expression in ``names``, without evaluating any Python.

    Args:
        text: the expression (a str; an int or float is taken as its decimal text).
        what: how the error message names it (``"entry H[1,1]"``, ``"definition S2"``).
        names: name -> sympy symbol or expression the text may use (a name mapping to an expression is
            replaced by it as the tree is built; :func:`substitute` replaces symbols afterwards).

    Returns:
        The sympy expression, the one sympy's own parser (``parse_expr`` with ``local_dict=names``)
        would build.

    Raises:
        InputError: not a string, a syntax error, a construct that is not allowed, an unknown name, a
            non-finite or complex number, an exponent or exact number too large (the message names
            ``what`` and quotes the offending text).
    """
    if isinstance(text, (int, float)) and not isinstance(text, bool):
        text = repr(text)
    if not isinstance(text, str) or not text.strip():
        raise InputError(f"{what}: expected an expression string, got {text!r}", text)
    source = text.strip()
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise InputError(f"{what}: cannot parse {_quote(text)} (SyntaxError: {exc.msg})", text) from None
    except (ValueError, RecursionError, MemoryError) as exc:  # huge literals, deep nesting: still the text's fault
        raise InputError(f"{what}: cannot parse {_quote(text)} ({type(exc).__name__}: {exc}; a sum of more than "
                         "about 900 terms nests too deep for Python's parser: split it with definitions)",
                         text) from None
    return _Builder(source, what, names).build(tree.body)


def substitute(expr: sp.Expr, values: Mapping[sp.Symbol, sp.Expr], what: str) -> sp.Expr:
    """``expr.xreplace(values)`` (the same rebuilt expression), with the same bounds as :func:`parse`:
    a power whose base became an exact number is checked before it is computed (``d**1000`` with
    ``d = 10**1000`` defined elsewhere is refused, not computed), every rebuilt node after.

    Raises:
        InputError: an exact number beyond :data:`MAX_BITS` bits would appear (the message names ``what``).
    """
    sizes = _Builder("", what, {})
    memo: dict[sp.Basic, sp.Basic] = {}

    def walk(node: sp.Basic) -> sp.Basic:
        if node in values:
            return values[node]
        if not node.args:
            return node
        done = memo.get(node)
        if done is not None:
            return done
        args = [walk(a) for a in node.args]
        if all(a is b for a, b in zip(args, node.args)):
            out = node
        else:
            if isinstance(node, sp.Pow) and isinstance(args[1], sp.Rational) \
                    and sizes.bits(args[0]) * abs(int(args[1].p)) > MAX_BITS:
                raise InputError(f"{what}: {sp.sstr(node)} with {sp.sstr(args[0])[:80]} substituted would be an "
                                 f"exact number of more than {MAX_BITS} bits", sp.sstr(node))
            out = sizes.sized(node.func(*args))
        memo[node] = out
        return out

    return walk(expr)


class _Builder:
    """Post-order walk of one expression tree with an explicit stack (a generated entry's sum of a few
    thousand terms is a left-nested chain deeper than Python's recursion limit)."""

    def __init__(self, source: str, what: str, names: Mapping[str, sp.Expr]):
        self.source, self.what, self.names = source, what, names
        self._bits: dict[sp.Basic, int] = {}
        self._lines = [line.encode() for line in source.split("\n")]  # ast offsets count UTF-8 bytes

    def segment(self, node: ast.AST) -> str:
        """The text of ``node`` (``ast.get_source_segment`` splits the whole source on every call)."""
        first, last = node.lineno - 1, node.end_lineno - 1
        if first == last:
            return self._lines[first][node.col_offset:node.end_col_offset].decode()
        parts = [self._lines[first][node.col_offset:], *self._lines[first + 1:last],
                 self._lines[last][:node.end_col_offset]]
        return b"\n".join(parts).decode()

    def refuse(self, node: ast.AST, why: str) -> InputError:
        segment = self.segment(node)
        return InputError(f"{self.what} = {_quote(self.source)}: {_quote(segment)} is not allowed ({why}; allowed: {_ALLOWED})",
                          segment)

    def build(self, root: ast.AST) -> sp.Expr:
        done: dict[int, sp.Expr] = {}
        stack: list[tuple[ast.AST, bool]] = [(root, False)]
        while stack:
            node, expanded = stack.pop()
            kids = self.children(node)
            if not expanded and kids:
                stack.append((node, True))
                stack.extend((k, False) for k in reversed(kids))
                continue
            done[id(node)] = self.node(node, [done.pop(id(k)) for k in kids])
        return done[id(root)]

    def children(self, node: ast.AST) -> list[ast.AST]:
        if isinstance(node, ast.BinOp):
            return [node.left, node.right]
        if isinstance(node, ast.UnaryOp):
            return [node.operand]
        if isinstance(node, ast.Call):
            self.check_call(node)
            return list(node.args)
        if isinstance(node, (ast.Constant, ast.Name)):
            return []
        raise self.refuse(node, f"{_describe(node)} is not an arithmetic expression")

    def check_call(self, node: ast.Call) -> None:
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            raise self.refuse(node, "only the listed functions may be called, by name")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise self.refuse(node, "a function takes plain arguments, no keywords or *")
        arity = FUNCTIONS[node.func.id][1]
        if len(node.args) != arity:
            raise self.refuse(node, f"{node.func.id} takes {arity} argument{'s' if arity > 1 else ''}, "
                                    f"got {len(node.args)}")

    def node(self, node: ast.AST, args: list[sp.Expr]) -> sp.Expr:
        if isinstance(node, ast.Constant):
            return self.number(node)
        if isinstance(node, ast.Name):
            if node.id in FUNCTIONS:
                raise self.refuse(node, f"{node.id} is a function: call it, {node.id}(...)")
            if node.id in CONSTANTS:
                return CONSTANTS[node.id]
            if node.id not in self.names:
                known = ", ".join(sorted(self.names))
                raise InputError(f"{self.what} = {_quote(self.source)} uses unknown symbols [{node.id!r}]; known: {known}",
                                 node.id)
            return _as_expr(self.names[node.id])
        if isinstance(node, ast.UnaryOp):
            if type(node.op) not in _UNARY:
                raise self.refuse(node, f"the operator {_describe(node.op)} is not arithmetic")
            return -args[0] if isinstance(node.op, ast.USub) else +args[0]
        if isinstance(node, ast.Call):
            return self.sized(FUNCTIONS[node.func.id][0](*args))
        op = type(node.op)
        if op not in _BINARY:
            hint = "; use ** for a power" if op is ast.BitXor else ""
            raise self.refuse(node, f"the operator {_describe(node.op)} is not arithmetic{hint}")
        a, b = args
        if op is ast.Pow:
            self.check_power(node, a, b)
            return self.sized(a ** b)
        if self.bits(a) + self.bits(b) > MAX_BITS:
            raise self.refuse(node, f"its exact result would exceed {MAX_BITS} bits")
        return self.sized({ast.Add: a.__add__, ast.Sub: a.__sub__, ast.Mult: a.__mul__, ast.Div: a.__truediv__}[op](b))

    def number(self, node: ast.Constant) -> sp.Expr:
        value = node.value
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.refuse(node, f"a {type(value).__name__} constant is not a real number")
        text = self.segment(node)
        if isinstance(value, int):  # exact, as sympy's parser makes it (Integer(1)/Integer(2) is 1/2)
            if value.bit_length() > MAX_BITS:
                raise self.refuse(node, f"an integer of more than {MAX_BITS} bits")
            return sp.Integer(value)
        if value != value or value in (float("inf"), float("-inf")):
            raise self.refuse(node, "the number is not finite")
        return sp.Float(text.replace("_", ""))  # the written digits, as sympy's parser keeps them

    def check_power(self, node: ast.AST, base: sp.Expr, exponent: sp.Expr) -> None:
        if not exponent.is_number:
            return
        if exponent.is_real is False:
            raise self.refuse(node, "a complex exponent")
        try:
            size = abs(float(sp.N(exponent, 15)))
        except (TypeError, ValueError):
            size = float("inf")
        if not size <= MAX_EXPONENT:
            raise self.refuse(node, f"a numeric exponent beyond ±{MAX_EXPONENT}")
        if isinstance(exponent, sp.Rational) and self.bits(base) * abs(int(exponent.p)) > MAX_BITS:
            raise self.refuse(node, f"its exact result would exceed {MAX_BITS} bits")

    def bits(self, expr: sp.Basic) -> int:
        """Largest numerator/denominator size [bits] among the exact rationals in ``expr`` (memoised:
        an operand is mostly made of sub-expressions already measured)."""
        known = self._bits.get(expr)
        if known is not None:
            return known
        if isinstance(expr, sp.Rational):
            out = max(int(expr.p).bit_length(), int(expr.q).bit_length())
        else:
            out = max((self.bits(a) for a in expr.args), default=0)
        self._bits[expr] = out
        return out

    def sized(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` after checking it is not undefined or infinite (``1/0``, ``0**-1``, ``log(0)``: a table
        entry is a finite real) and no exact rational in it outgrew :data:`MAX_BITS` (sympy may combine
        coefficients the pre-checks bound only roughly)."""
        # every sub-expression passed here when it was built, so a new zoo/nan/oo is this node or, as
        # sympy sorts numbers first, its leading coefficient
        if expr in _UNDEFINED or (expr.args and expr.args[0] in _UNDEFINED):
            raise InputError(f"{self.what}{' = ' + _quote(self.source) if self.source else ''} is undefined or "
                             f"infinite ({sp.sstr(expr)[:80]}: a division by zero?)", sp.sstr(expr)[:80])
        if self.bits(expr) > MAX_BITS:
            raise InputError(f"{self.what}{' = ' + _quote(self.source) if self.source else ''}: an exact number of more than {MAX_BITS} bits", expr)
        return expr


def _quote(text: str, limit: int = 160) -> str:
    """``repr(text)``, cut to ``limit`` characters with its length said (an error quotes the text, and a
    generated entry can be 100 kB)."""
    return repr(text) if len(text) <= limit else f"{text[:limit]!r}... ({len(text)} characters)"


def _as_expr(value: object) -> sp.Expr:
    """A value of the caller's name table (a sympy symbol or expression, or a number) as sympy."""
    if isinstance(value, sp.Basic):
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return sp.Integer(value)
    if isinstance(value, float):
        return sp.Float(value)
    raise TypeError(f"a name must map to a sympy expression or a number, got {type(value).__name__}")


def _describe(node: ast.AST) -> str:
    names = {ast.Attribute: "attribute access", ast.Subscript: "a subscript", ast.Lambda: "a lambda",
             ast.ListComp: "a comprehension", ast.SetComp: "a comprehension", ast.DictComp: "a comprehension",
             ast.GeneratorExp: "a comprehension", ast.Compare: "a comparison", ast.BoolOp: "a boolean operator",
             ast.IfExp: "a conditional", ast.NamedExpr: "an assignment", ast.JoinedStr: "an f-string",
             ast.Tuple: "a tuple", ast.List: "a list", ast.Dict: "a dict", ast.Set: "a set", ast.Await: "await",
             ast.Yield: "yield", ast.YieldFrom: "yield", ast.Starred: "a starred expression",
             ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.BitXor: "^", ast.BitAnd: "&",
             ast.BitOr: "|", ast.LShift: "<<", ast.RShift: ">>", ast.Invert: "~", ast.Not: "not"}
    return names.get(type(node), type(node).__name__)
