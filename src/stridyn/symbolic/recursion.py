"""The equations of motion as a recursion unrolled over the chain: a straight-line program of temporaries.

SYMORO's customised Newton–Euler (Khalil & Kleinfinger) and RobCoGen do not expand the entries of the
mass matrix into closed forms: they run the recursive algorithms once on symbols and keep, as a new
variable, every intermediate element that is neither zero nor a number. :class:`Tape` is that idea: each
vector component or scalar the passes compute goes through :meth:`Tape.put`, which folds numbers
(sympy does it on construction), drops zeros structurally, snaps coefficients below a relative 1e-12 and
returns the existing variable when the same expression (or its negative) was made before, so the common
subexpressions of the recursion are shared. Each expression stays a few operations long, so the cost
of the derivation is the operation count of the algorithms, not of the closed forms.

Spatial algebra (Featherstone) in root-frame components about the root origin: a joint's motion axis
is ``S = [z; o × z]`` (revolute, axis z through the joint origin o) or ``[0; z]`` (prismatic); a
body's spatial inertia is ``(m, h = m c, J)`` with J its rotational inertia about the root origin, so
composite inertias are plain sums. Then

* H (composite rigid bodies): ``H_ij = S_i · (I^c_j S_j)`` for i ≤ j, ``I^c_j`` the inertia of links j..n;
* B (the velocity-product coefficients, bilinear form of the Newton–Euler velocity terms):
  ``B[i,(j,k)] = X_jk · I^c_L S_i − X_ji · I^c_L S_k − X_ki · I^c_L S_j``, ``X_ab = S_a × S_b``,
  ``L = max(i, k)`` (j ≤ k; for j = k the first term vanishes and the last two are one);
* coriolis (a Newton–Euler velocity pass), G (``G_i = -(z_i × h^c_i + m^c_i v_i)``, the composite
  first moment), A (tip Jacobian columns ``z_i × x_tip + v_i``) and d (the root's motion ``[ω; 0]``,
  ``[α; accel]`` added to the Newton–Euler pass, minus the pass without it) follow in O(n).
"""

from __future__ import annotations

import sympy as sp

_RELATIVE = 1e-12  # a term of a sum whose float coefficient is below this fraction of the largest is noise


class Tape:
    """The straight-line program: ``defs`` is the list of (temporary symbol, expression of inputs and
    earlier temporaries), in order; :meth:`put` is the only way a value enters it."""

    def __init__(self, prefix: str = "x"):
        self.prefix = prefix
        self.defs: list[tuple[sp.Symbol, sp.Expr]] = []
        self._index: dict[sp.Expr, sp.Symbol] = {}
        self.temps: dict[sp.Symbol, int] = {}
        self._full: dict[sp.Symbol, sp.Expr] = {}

    def put(self, expr) -> sp.Expr:
        """``expr`` as a number, an input symbol, a scaled symbol or a temporary (new or shared)."""
        expr = _snap(sp.sympify(expr))
        if expr.is_number or expr.is_Symbol:
            return expr
        if expr.is_Mul and len(expr.args) == 2 and expr.args[0].is_number and expr.args[1].is_Symbol:
            return expr  # c * x costs one product wherever it is used: no variable of its own
        hit = self._index.get(expr)
        if hit is not None:
            return hit
        neg = -expr
        hit = self._index.get(neg)
        if hit is not None:
            return -hit
        s = sp.Symbol(f"{self.prefix}{len(self.defs)}", real=True)
        self.temps[s] = len(self.defs)
        self.defs.append((s, expr))
        self._index[expr] = s
        return s

    def used(self, outputs) -> list[tuple[sp.Symbol, sp.Expr]]:
        """The definitions the ``outputs`` (expressions) need, in order (dead code dropped)."""
        need = set()
        stack = [s for e in outputs for s in _atoms(e) if s in self.temps]
        while stack:
            s = stack.pop()
            if s in need:
                continue
            need.add(s)
            stack.extend(a for a in _atoms(self.defs[self.temps[s]][1]) if a in self.temps and a not in need)
        return [d for d in self.defs if d[0] in need]

    def expand(self, exprs) -> list[sp.Expr]:
        """``exprs`` with every temporary replaced by its definition, recursively (the closed forms);
        the expanded temporaries are remembered for the next call."""
        full = self._full
        for s, e in self.used([x for x in exprs if not (_atoms(x) <= full.keys())]):
            if s not in full:
                full[s] = e.xreplace({a: full[a] for a in _atoms(e) if a in full})
        return [sp.sympify(e).xreplace({a: full[a] for a in _atoms(e) if a in full}) for e in exprs]


def _atoms(e) -> set:
    return e.free_symbols if isinstance(e, sp.Basic) else set()


def _snap(expr: sp.Expr) -> sp.Expr:
    """Drop the terms of a sum whose float coefficient is below a relative 1e-12 of the largest one."""
    if not expr.is_Add:
        return expr
    coeffs = [t.as_coeff_Mul()[0] for t in expr.args]
    if not any(c.is_Float for c in coeffs):
        return expr
    mags = [abs(float(c)) for c in coeffs]
    top = max(mags)
    if min(mags) >= _RELATIVE * top:
        return expr
    return sp.Add(*[t for t, m in zip(expr.args, mags) if m >= _RELATIVE * top])


# --- vectors as lists of tape values ------------------------------------------------------------------

class Vec:
    """3-vector and spatial (6-vector) helpers writing every component to one tape."""

    def __init__(self, tape: Tape):
        self.t = tape

    def add(self, a, b):
        return [self.t.put(x + y) for x, y in zip(a, b)]

    def scale(self, a, s):
        return [self.t.put(x * s) for x in a]

    def dot(self, a, b):
        return self.t.put(sp.Add(*[x * y for x, y in zip(a, b)]))

    def cross(self, a, b):
        p = self.t.put
        return [p(a[1] * b[2] - a[2] * b[1]), p(a[2] * b[0] - a[0] * b[2]), p(a[0] * b[1] - a[1] * b[0])]

    def matvec(self, M, v):
        return [self.t.put(sp.Add(*[M[i][j] * v[j] for j in range(3)])) for i in range(3)]

    def matTvec(self, M, v):
        return [self.t.put(sp.Add(*[M[j][i] * v[j] for j in range(3)])) for i in range(3)]

    def matmul(self, A, B):
        return [[self.t.put(sp.Add(*[A[i][k] * B[k][j] for k in range(3)])) for j in range(3)] for i in range(3)]

    # spatial: motion [w; v], force [n; f]
    def mcross(self, a, b):
        """Motion × motion: [w1 × w2; w1 × v2 + v1 × w2]."""
        w = self.cross(a[:3], b[:3])
        v = self.add(self.cross(a[:3], b[3:]), self.cross(a[3:], b[:3]))
        return w + v

    def fcross(self, a, f):
        """Motion ×* force: [w × n + v × f; w × f]."""
        return self.add(self.cross(a[:3], f[:3]), self.cross(a[3:], f[3:])) + self.cross(a[:3], f[3:])

    def inertia_times(self, I, s):
        """Spatial inertia (m, h, J) times motion [w; v]: [J w + h × v; m v - h × w]."""
        m, h, J = I
        Jw = [self.t.put(sp.Add(*[J[i][j] * s[j] for j in range(3)])) for i in range(3)]
        top = self.add(Jw, self.cross(h, s[3:]))
        hw = self.cross(h, s[:3])
        return top + [self.t.put(m * s[3 + i] - hw[i]) for i in range(3)]


def _rotation(axis, c, s):
    """Rotation by the angle with cosine c and sine s about the unit ``axis`` (Rodrigues), as nested lists."""
    x, y, z = axis
    K = [[0, -z, y], [z, 0, -x], [-y, x, 0]]
    K2 = [[sum(K[i][k] * K[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return [[(1 if i == j else 0) + s * K[i][j] + (1 - c) * K2[i][j] for j in range(3)] for i in range(3)]


def unroll(chain, P, q, qd, omega, alpha, accel, rotation, g_world, exact):
    """Run the passes of the module docstring on symbols; returns (tape, outputs) with outputs a dict of
    nested lists of tape values: H (n, n), B (n, n(n+1)/2), G (n, 3), A (n, 3), d (n,), coriolis (n,),
    gravity (n,).

    Args:
        chain: the :class:`~stridyn.symbolic.chain.Chain`.
        P: parameter lookup, name of :func:`~stridyn.symbolic.derivation.parameter_table` -> number or symbol.
        q, qd: joint symbols; omega, alpha, accel: the root's motion symbols (root-frame components);
        rotation: (3, 3) symbols root to world; g_world: gravity symbols (world components).
        exact: a rotation or axis entry (float) -> exact number (snapped).
    """
    tape = Tape()
    V = Vec(tape)
    put = tape.put
    n = len(chain.joints)
    zero3 = [sp.S.Zero] * 3
    R = [[sp.S.One if i == j else sp.S.Zero for j in range(3)] for i in range(3)]
    p = list(zero3)
    S, bodies = [], []  # motion axes [z; o x z] and spatial inertias (m, h, J) in root components
    for k, jt in enumerate(chain.joints):
        kk = k + 1
        t = [P(f"p{a}{kk}") for a in "xyz"]
        p = V.add(p, V.matvec(R, t))
        Rf = [[exact(jt.rotation[i, j]) for j in range(3)] for i in range(3)]
        R = V.matmul(R, Rf)
        axis = [exact(x) for x in jt.axis]
        z = V.matvec(R, axis)
        if jt.kind == "revolute":
            R = V.matmul(R, _rotation(axis, put(sp.cos(q[k])), put(sp.sin(q[k]))))
            S.append(z + V.cross(p, z))
        else:
            p = V.add(p, V.scale(z, q[k]))
            S.append(list(zero3) + z)
        m = P(f"m{kk}")
        c = V.add(p, V.matvec(R, [P(f"c{a}{kk}") for a in "xyz"]))
        Iv = {nm: P(f"I{nm}{kk}") for nm in ("xx", "yy", "zz", "xy", "xz", "yz")}
        Il = [[Iv["xx"], Iv["xy"], Iv["xz"]], [Iv["xy"], Iv["yy"], Iv["yz"]], [Iv["xz"], Iv["yz"], Iv["zz"]]]
        RI = V.matmul(R, Il)
        cc = [[put(m * c[i] * c[j]) for j in range(3)] for i in range(3)]
        c2 = put(cc[0][0] + cc[1][1] + cc[2][2])
        J = [[None] * 3 for _ in range(3)]
        for i in range(3):
            for j in range(i, 3):
                J[i][j] = J[j][i] = put(sp.Add(*[RI[i][b] * R[j][b] for b in range(3)])
                                        + (c2 if i == j else 0) - cc[i][j])
        bodies.append((m, V.scale(c, m), J))
    x_tip = V.add(p, V.matvec(R, [P(f"p{a}_tip") for a in "xyz"]))
    R_tip = V.matmul(R, [[exact(chain.tip_rotation[i, j]) for j in range(3)] for i in range(3)])

    # composite inertias of links k..n (plain sums: one frame, one point)
    comp = [None] * n
    acc = None
    for k in range(n - 1, -1, -1):
        m, h, J = bodies[k]
        if acc is not None:
            m = put(m + acc[0])
            h = V.add(h, acc[1])
            J = [[put(J[i][j] + acc[2][i][j]) for j in range(3)] for i in range(3)]
        comp[k] = acc = (m, h, J)

    # H and B: h_{L,m} = I^c_L S_m, X_ab = S_a x S_b
    hLm = {(L, m): V.inertia_times(comp[L], S[m]) for L in range(n) for m in range(L + 1)}
    X = {(a, b): V.mcross(S[a], S[b]) for a in range(n) for b in range(a + 1, n)}

    def cross_axes(a, b):  # X_ab with X_ba = -X_ab, X_aa = 0
        if a == b:
            return None
        return X[(a, b)] if a < b else [-x for x in X[(b, a)]]

    H = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(i, n):
            H[i][j] = H[j][i] = V.dot(S[i], hLm[(j, j)])
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    B = [[None] * len(pairs) for _ in range(n)]
    for c, (j, k) in enumerate(pairs):
        for i in range(n):
            L = max(i, k)
            if j == k:
                terms = [(-1, j, i, j)]
            else:
                terms = [(1, j, k, i), (-1, j, i, k), (-1, k, i, j)]
            terms = [(sg, cross_axes(a, b), hLm[(L, hm)]) for sg, a, b, hm in terms if a != b]
            B[i][c] = put(sp.Add(*[sg * sp.Add(*[x * y for x, y in zip(Xab, hv)]) for sg, Xab, hv in terms]))

    # G, gravity, A
    G = []
    for i in range(n):
        mc, hc, _ = comp[i]
        wxh = V.cross(S[i][:3], hc)
        G.append([put(-(wxh[a] + mc * S[i][3 + a])) for a in range(3)])
    g_body = [put(sp.Add(*[rotation[j, a] * g_world[j] for j in range(3)])) for a in range(3)]
    gravity = [V.dot(G[i], g_body) for i in range(n)]
    A = []
    for i in range(n):
        col = V.add(V.cross(S[i][:3], x_tip), S[i][3:])
        A.append(V.matTvec(R_tip, col))

    # Newton-Euler passes: velocity terms (root still), and the root's motion V0 = [omega; 0], A0 = [alpha; accel]
    V0, A0 = list(omega) + list(zero3), list(alpha) + list(accel)
    vel = [sp.S.Zero] * 6
    acc6 = [sp.S.Zero] * 6
    f_vel, f_base = [None] * n, [None] * n
    for l in range(n):
        Sq = V.scale(S[l], qd[l])
        acc6 = V.add(acc6, V.mcross(vel, Sq))  # d/dt S_l = V_(l-1) x S_l (S_l x S_l = 0)
        vel = V.add(vel, Sq)
        Iv_ = V.inertia_times(bodies[l], vel)
        f_vel[l] = V.add(V.inertia_times(bodies[l], acc6), V.fcross(vel, Iv_))
        # base terms of link l that involve its relative velocity: I (V0 x V) + V0 x* I V + V x* I V0
        IV0 = V.inertia_times(bodies[l], V0)
        f_base[l] = V.add(V.add(V.inertia_times(bodies[l], V.mcross(V0, vel)), V.fcross(V0, Iv_)), V.fcross(vel, IV0))
    coriolis, d = [None] * n, [None] * n
    sv = sb = None
    for i in range(n - 1, -1, -1):
        sv = f_vel[i] if sv is None else V.add(sv, f_vel[i])
        sb = f_base[i] if sb is None else V.add(sb, f_base[i])
        coriolis[i] = V.dot(S[i], sv)
        whole = V.add(V.inertia_times(comp[i], A0), V.fcross(V0, V.inertia_times(comp[i], V0)))  # I^c A0 + V0 x* I^c V0
        d[i] = put(-V.dot(S[i], V.add(whole, sb)))
    return tape, {"H": H, "B": B, "G": G, "A": A, "d": d, "coriolis": coriolis, "gravity": gravity}
