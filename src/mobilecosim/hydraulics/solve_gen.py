"""Writes the body of :func:`mobilecosim.hydraulics.kernel.solve_structured_flat` (unrolled for the Jacobian
sparsity ``kernel.JAC_PATTERN``): ``python -m mobilecosim.hydraulics.solve_gen`` prints it; paste it into the
function after changing the pattern (rhs_jac_flat writes new Jacobian entries) and clear numba's cache.

Same algorithm as the loop form it replaced (Schur complement of the 2x2 mechanical blocks, 4x4 Gaussian
elimination with partial pivoting), same operations in the same order; products with structurally zero
entries are left out, and the Schur complement, eliminated rows and right-hand side are local variables."""

from __future__ import annotations

from mobilecosim.hydraulics.kernel import JAC_PATTERN, MECH_BLOCKS, N_PRESS, N_X


def render() -> str:
    """Source of the function body (indented by 4 spaces)."""
    NZ = dict(enumerate(JAC_PATTERN))
    NP = N_PRESS
    MB = MECH_BLOCKS
    L = []
    MB_E = {}
    def e(s, ind=1): L.append("    " * ind + s)
    def nz(i, j): return j in NZ[i]
    def J(i, j): return f"w[W_J + {i * N_X + j}]"
    e("# pressure block of I - g J and the right-hand side in locals (registers); structural zeros are 0.0")
    for i in range(NP):
        for j in range(NP):
            if nz(i, j):
                e(f"s{i}{j} = -g * {J(i, j)}" + (" + 1.0" if i == j else ""))
            elif i == j:
                e(f"s{i}{j} = 1.0")
            else:
                e(f"s{i}{j} = 0.0")
    for i in range(N_X):
        e(f"r{i} = w[orr + {i}]")
    for a in MB:
        b = a + 1
        e(f"# mechanical block ({a}, {b})")
        e(f"m00 = " + (f"1.0 - g * {J(a, a)}" if nz(a, a) else "1.0"))
        e(f"m01 = " + (f"-g * {J(a, b)}" if nz(a, b) else "0.0"))
        e(f"m10 = " + (f"-g * {J(b, a)}" if nz(b, a) else "0.0"))
        e(f"m11 = " + (f"1.0 - g * {J(b, b)}" if nz(b, b) else "1.0"))
        e("det = m00 * m11 - m01 * m10"); e("if det == 0.0:"); e("return False", 2)
        e("idet = 1.0 / det"); e("i00 = m11 * idet"); e("i01 = -m01 * idet"); e("i10 = -m10 * idet"); e("i11 = m00 * idet")
        e(f"e0 = i00 * r{a} + i01 * r{b}"); e(f"e1 = i10 * r{a} + i11 * r{b}")
        Ecols = []
        for j in range(NP):
            t0, t1 = nz(a, j), nz(b, j)
            if not (t0 or t1):
                continue
            Ecols.append(j)
            if t0: e(f"d0 = -g * {J(a, j)}")
            if t1: e(f"d1 = -g * {J(b, j)}")
            def comb(x, y):
                terms = ([f"{x} * d0"] if t0 else []) + ([f"{y} * d1"] if t1 else [])
                return " + ".join(terms)
            e(f"E{a}{j} = {comb('i00', 'i01')}"); e(f"E{b}{j} = {comb('i10', 'i11')}")
        for i in range(NP):
            u0, u1 = nz(i, a), nz(i, b)
            if not (u0 or u1):
                continue
            if u0: e(f"c0 = -g * {J(i, a)}")
            if u1: e(f"c1 = -g * {J(i, b)}")
            def comb(x, y):
                return " + ".join(([f"c0 * {x}"] if u0 else []) + ([f"c1 * {y}"] if u1 else []))
            for j in Ecols:
                e(f"s{i}{j} -= {comb(f'E{a}{j}', f'E{b}{j}')}")
            e(f"r{i} -= {comb('e0', 'e1')}")
        e(f"r{a} = e0"); e(f"r{b} = e1")
        MB_E[a] = Ecols
    e("# 4x4 Gaussian elimination with partial pivoting (rows swapped by constant-index branches)")
    for k in range(NP):
        e(f"vmax = abs(s{k}{k})"); e(f"imax = {k}")
        for i in range(k + 1, NP):
            e(f"if abs(s{i}{k}) > vmax:"); e(f"vmax = abs(s{i}{k})", 2); e(f"imax = {i}", 2)
        e("if vmax == 0.0:"); e("return False", 2)
        for i in range(k + 1, NP):
            e(f"if imax == {i}:")
            for j in range(k, NP):
                e(f"s{k}{j}, s{i}{j} = s{i}{j}, s{k}{j}", 2)
            e(f"r{k}, r{i} = r{i}, r{k}", 2)
        e(f"inv = 1.0 / s{k}{k}"); e(f"s{k}{k} = inv")
        for i in range(k + 1, NP):
            e(f"m = s{i}{k} * inv"); e("if m != 0.0:")
            for j in range(k + 1, NP):
                e(f"s{i}{j} -= m * s{k}{j}", 2)
            e(f"r{i} -= m * r{k}", 2)
    for i in range(NP - 1, -1, -1):
        e(f"sm = r{i}")
        for j in range(i + 1, NP):
            e(f"sm -= s{i}{j} * r{j}")
        e(f"r{i} = sm * s{i}{i}")
    e("# back substitution of the mechanical pairs")
    for a in MB:
        b = a + 1
        cols = MB_E[a]
        e(f"r{a} -= " + " + ".join(f"E{a}{j} * r{j}" for j in cols) if cols else "pass")
        e(f"r{b} -= " + " + ".join(f"E{b}{j} * r{j}" for j in cols) if cols else "pass")
    for i in range(N_X):
        e(f"w[orr + {i}] = r{i}")
    e("return True")
    return "\n".join(L)


if __name__ == "__main__":
    print(render())
