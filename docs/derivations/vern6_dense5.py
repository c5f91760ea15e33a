#!/usr/bin/env python3
"""The continuous extension of order 5 of Verner's "most efficient" 6(5) pair over one extra
stage (c = 1/2), as `src/transient/rk/vern6.rs` uses it: its weights b_i(theta) =
sum_k Q_ik theta^k, k = 1..5, printed as that file's `Q`.

The tableau (stages 1..9 of the step, stage 10 the extra one) is Verner's, in the exact
rationals OrdinaryDiffEq's `Vern6` carries (lib/OrdinaryDiffEqVerner/src/verner_tableaus.jl,
the generic-type constructors). Conditions, in rational arithmetic throughout:
- for every rooted tree t of up to 5 nodes (17 trees) and every theta,
  sum_i b_i(theta) Phi_i(t) = theta^|t| / gamma(t), Phi the elementary weights: for each power
  theta^k, sum_i Q_ik Phi_i(t) = [k = |t|] / gamma(t);
- b(1) = b (the extension ends on the step's y_new), b_2 = b_3 = 0 (as the step's b).
They leave a 4-parameter family; of it, the one that minimizes the sum of squares of the
order-6 error sum_i b_i(theta) Phi_i(t) - theta^6 / gamma(t) over the 20 trees of 6 nodes and
theta = 0, 0.05, .., 1 (exact normal equations). Run: python3 vern6_dense5.py
"""
import itertools
import math
from fractions import Fraction as F

S = 10
C = [F("0"), F("3/50"), F("1439/15000"), F("1439/10000"), F("4973/10000"), F("389/400"), F("1999/2000"), F("1"), F("1"), F("1/2")]
A = {
    (1, 0): F("3/50"),
    (2, 0): F("519479/27000000"),
    (2, 1): F("2070721/27000000"),
    (3, 0): F("1439/40000"),
    (3, 2): F("4317/40000"),
    (4, 0): F("109225017611/82828840000"),
    (4, 2): F("-417627820623/82828840000"),
    (4, 3): F("43699198143/10353605000"),
    (5, 0): F("-8036815292643907349452552172369/191934985946683241245914401600"),
    (5, 2): F("246134619571490020064824665/1543816496655405117602368"),
    (5, 3): F("-13880495956885686234074067279/113663489566254201783474344"),
    (5, 4): F("755005057777788994734129/136485922925633667082436"),
    (6, 0): F("-1663299841566102097180506666498880934230261/30558424506156170307020957791311384232000"),
    (6, 2): F("130838124195285491799043628811093033/631862949514135618861563657970240"),
    (6, 3): F("-3287100453856023634160618787153901962873/20724314915376755629135711026851409200"),
    (6, 4): F("2771826790140332140865242520369241/396438716042723436917079980147600"),
    (6, 5): F("-1799166916139193/96743806114007800"),
    (7, 0): F("-832144750039369683895428386437986853923637763/15222974550069600748763651844667619945204887"),
    (7, 2): F("818622075710363565982285196611368750/3936576237903728151856072395343129"),
    (7, 3): F("-9818985165491658464841194581385463434793741875/61642597962658994069869370923196463581866011"),
    (7, 4): F("31796692141848558720425711042548134769375/4530254033500045975557858016006308628092"),
    (7, 5): F("-14064542118843830075/766928748264306853644"),
    (7, 6): F("-1424670304836288125/2782839104764768088217"),
    (8, 0): F("382735282417/11129397249634"),
    (8, 3): F("5535620703125000/21434089949505429"),
    (8, 4): F("13867056347656250/32943296570459319"),
    (8, 5): F("626271188750/142160006043"),
    (8, 6): F("-51160788125000/289890548217"),
    (8, 7): F("163193540017/946795234"),
    (9, 0): F("35289331988986254405692535758830683/2135620454874580332949729350544993288"),
    (9, 3): F("313937014583068512255490687992212890625/1028247080705354654473994781524199691557"),
    (9, 4): F("1309307687253621245836726130885318359375/6321490412177191231557635904400612215708"),
    (9, 5): F("-35295844079877524186147726060781875/27279088881521314684841470427640876"),
    (9, 6): F("794353492803973228770716697389421875/13906777037439977359946774228636361"),
    (9, 7): F("-15228408956329265381787438679500067/272520859345009876882656783678732"),
    (9, 8): F("28587810357600962662801/1151340224617184234295192"),
}


def tree_list(n):
    """The rooted trees of n nodes, each a sorted tuple of its subtrees."""
    if n == 1:
        return [()]
    out = set()

    def parts(m, largest):
        if m == 0:
            yield []
            return
        for s in range(min(m, largest), 0, -1):
            for rest in parts(m - s, s):
                yield [s] + rest

    for p in parts(n - 1, n - 1):
        for combo in itertools.product(*[tree_list(s) for s in p]):
            out.add(tuple(sorted(combo)))
    return sorted(out)


def nodes(t):
    return 1 + sum(nodes(c) for c in t)


def gamma(t):
    g = nodes(t)
    for c in t:
        g *= gamma(c)
    return g


a = [[A.get((i, j), F(0)) for j in range(S)] for i in range(S)]
b = a[8][:]
_memo = {}


def phi(t):
    """Phi_i(t) for every stage i."""
    if t not in _memo:
        v = [F(1)] * S
        for c in t:
            pc = phi(c)
            v = [v[i] * sum(a[i][j] * pc[j] for j in range(S)) for i in range(S)]
        _memo[t] = v
    return _memo[t]


def rref(m, n):
    """Reduced row echelon form of the rows m (n unknowns, then the right-hand side)."""
    m = [r[:] for r in m]
    piv, r = [], 0
    for c in range(n):
        p = next((i for i in range(r, len(m)) if m[i][c] != 0), None)
        if p is None:
            continue
        m[r], m[p] = m[p], m[r]
        inv = 1 / m[r][c]
        m[r] = [x * inv for x in m[r]]
        for i in range(len(m)):
            if i != r and m[i][c] != 0:
                f = m[i][c]
                m[i] = [x - f * y for x, y in zip(m[i], m[r])]
        piv.append(c)
        r += 1
    assert all(row[n] == 0 for row in m[r:]), "inconsistent conditions"
    return m[:r], piv


def main():
    # The step itself: order 6 exactly.
    for n in range(1, 7):
        for t in tree_list(n):
            assert sum(b[i] * phi(t)[i] for i in range(S)) == F(1, gamma(t))
    idx = [0, 3, 4, 5, 6, 7, 8, 9]
    deg = 5
    nu = len(idx) * deg
    col = lambda ii, k: ii * deg + k - 1
    rows = []
    for n in range(1, 6):
        for t in tree_list(n):
            for k in range(1, deg + 1):
                r = [F(0)] * (nu + 1)
                for ii, i in enumerate(idx):
                    r[col(ii, k)] = phi(t)[i]
                r[nu] = F(1, gamma(t)) if k == n else F(0)
                rows.append(r)
    for ii, i in enumerate(idx):
        r = [F(0)] * (nu + 1)
        for k in range(1, deg + 1):
            r[col(ii, k)] = F(1)
        r[nu] = b[i]
        rows.append(r)
    m, piv = rref(rows, nu)
    free = [c for c in range(nu) if c not in piv]
    x0 = [F(0)] * nu
    for i, c in enumerate(piv):
        x0[c] = m[i][nu]
    null = []
    for f in free:
        x = [F(0)] * nu
        x[f] = F(1)
        for i, c in enumerate(piv):
            x[c] = -m[i][f]
        null.append(x)
    six = tree_list(6)

    def error6(x):
        e = []
        for j in range(21):
            th = F(j, 20)
            w = [F(0)] * S
            for ii, i in enumerate(idx):
                w[i] = sum(x[col(ii, k)] * th**k for k in range(1, deg + 1))
            for t in six:
                e.append(sum(w[i] * phi(t)[i] for i in range(S)) - th**6 / gamma(t))
        return e

    e0 = error6(x0)
    jac = [[p - q for p, q in zip(error6([u + v for u, v in zip(x0, z)]), e0)] for z in null]
    nf = len(null)
    normal = [[sum(p * q for p, q in zip(jac[r], jac[c])) for c in range(nf)]
              + [-sum(p * q for p, q in zip(jac[r], e0))] for r in range(nf)]
    mz, _ = rref(normal, nf)
    z = [row[nf] for row in mz]
    x = [x0[q] + sum(z[j] * null[j][q] for j in range(nf)) for q in range(nu)]
    assert all(sum(r[q] * x[q] for q in range(nu)) == r[nu] for r in rows)
    rms = lambda e: math.sqrt(sum(float(v) ** 2 for v in e) / len(e))
    print(f"# {nf}-parameter family; order-6 error RMS {rms(e0):.3e} (particular), "
          f"{rms(error6(x)):.3e} (taken)")
    print("const Q: [[f64; 5]; 8] = [")
    for ii, i in enumerate(idx):
        print("    [" + ", ".join(repr(float(x[col(ii, k)])) for k in range(1, deg + 1)) + f"], // stage {i + 1}")
    print("];")


if __name__ == "__main__":
    main()
