"""Analytic reaction-field energy of point charges inside a dielectric sphere (Kirkwood 1934).

A sphere of radius a and dielectric eps_in in a medium eps_out (no ions) holds charges q_i at
x_i (|x_i| < a, centre at the origin). The reaction potential inside, from charge j, is
    phi_j(x) = q_j / eps_in * sum_n (n+1)(eps_in - eps_out) / ((n+1) eps_out + n eps_in)
               * |x_j|^n |x|^n / a^(2n+1) * P_n(cos angle(x, x_j))
(in units of e / (4 pi eps0 Angstrom)), so the energy is 1/2 sum_ij q_i phi_j(x_i). With one
centred charge only n = 0 remains: the Born energy -q^2/(2a) (1/eps_in - 1/eps_out).

Run as a script it checks itself (Born limit, symmetry, eps_in = eps_out) and exits non-zero
on failure.
"""
import math
import sys

import numpy as np

# e^2 N_A / (4 pi eps0 Angstrom) in kJ/mol, from the exact SI values of e and N_A and CODATA 2018 eps0.
ELEMENTARY_CHARGE = 1.602176634e-19
VACUUM_PERMITTIVITY = 8.8541878128e-12
AVOGADRO = 6.02214076e23
COULOMB_KJ_MOL_A = ELEMENTARY_CHARGE**2 * AVOGADRO / (4.0 * math.pi * VACUUM_PERMITTIVITY * 1e-10) / 1000.0


def born_energy(q, a, eps_in=1.0, eps_out=78.54):
    """Born solvation energy of charge q (e) in a sphere of radius a (Angstrom), kJ/mol."""
    return -0.5 * q * q / a * (1.0 / eps_in - 1.0 / eps_out) * COULOMB_KJ_MOL_A


def kirkwood_energy(charges, positions, a, eps_in=1.0, eps_out=78.54, centre=(0.0, 0.0, 0.0),
                    tol=1e-15, max_terms=2000):
    """Reaction-field energy (kJ/mol) of charges (e) at positions (Angstrom) in the sphere.

    The series is summed until a term falls below tol times the running sum; it converges as
    (r_i r_j / a^2)^n, so charges on the sphere itself are refused.
    """
    q = np.asarray(charges, dtype=float)
    x = np.asarray(positions, dtype=float).reshape(-1, 3) - np.asarray(centre, dtype=float)
    r = np.linalg.norm(x, axis=1)
    if np.any(r >= a):
        raise ValueError("every charge must lie strictly inside the sphere")
    rr = np.outer(r, r)
    with np.errstate(invalid="ignore", divide="ignore"):
        cosg = (x @ x.T) / rr
    cosg = np.where(rr > 0, np.clip(cosg, -1.0, 1.0), 1.0)  # a centred charge only has n = 0
    qq = np.outer(q, q)
    t = rr / (a * a)
    total = 0.0
    p_prev, p_cur = np.ones_like(cosg), cosg  # Legendre P_0, P_1 (Bonnet's recurrence below)
    tn = np.ones_like(t)
    for n in range(max_terms):
        pn = p_prev if n == 0 else p_cur
        factor = (n + 1) * (eps_in - eps_out) / (eps_in * ((n + 1) * eps_out + n * eps_in))
        term = 0.5 * factor / a * float(np.sum(qq * tn * pn))
        total += term
        if n > 2 and abs(term) <= tol * max(abs(total), 1e-300):
            break
        if n >= 1:
            p_prev, p_cur = p_cur, ((2 * n + 1) * cosg * p_cur - n * p_prev) / (n + 1)
        tn = tn * t
    else:
        raise RuntimeError("Kirkwood series did not converge")
    return total * COULOMB_KJ_MOL_A


def _check():
    failures = []
    born = born_energy(1.0, 3.0)
    if abs(born - (-228.61)) > 0.01:
        failures.append(f"Born energy {born:.4f}, expected -228.61")
    centred = kirkwood_energy([1.0], [[0, 0, 0]], 3.0)
    if abs(centred - born) > 1e-9 * abs(born):
        failures.append(f"centred charge {centred:.6f} differs from Born {born:.6f}")
    shifted = kirkwood_energy([1.0], [[5, 5, 5]], 3.0, centre=(5, 5, 5))
    if abs(shifted - born) > 1e-9 * abs(born):
        failures.append("a centred charge in a shifted sphere differs from Born")
    if abs(kirkwood_energy([1.0, -0.5], [[1, 0, 0], [0, 1, 0]], 3.0, 4.0, 4.0)) > 1e-12:
        failures.append("eps_in = eps_out gives a non-zero energy")
    # An off-centre charge meets its image more strongly than a centred one (more negative).
    off = kirkwood_energy([1.0], [[2.0, 0, 0]], 3.0)
    if not off < born:
        failures.append(f"off-centre charge {off:.4f} is not below Born {born:.4f}")
    # One charge off centre: the closed form of the single-charge series (n-sum in t = (r/a)^2)
    # against a direct sum with many terms; and the pair energy is symmetric under relabelling.
    a, e1, e2 = 3.0, 1.0, 78.54
    pos = [[1.5, 0, 0], [-0.5, 1.2, 0.4], [0.3, -0.6, -1.3]]
    w1 = kirkwood_energy([1.0, -1.0, 0.5], pos, a, e1, e2)
    w2 = kirkwood_energy([0.5, -1.0, 1.0], pos[::-1], a, e1, e2)
    if abs(w1 - w2) > 1e-9 * abs(w1):
        failures.append("energy depends on the order of the charges")
    direct = 0.0
    t = (1.5 / a) ** 2
    for n in range(400):
        direct += 0.5 / a * (n + 1) * (e1 - e2) / (e1 * ((n + 1) * e2 + n * e1)) * t**n
    direct *= COULOMB_KJ_MOL_A
    single = kirkwood_energy([1.0], [pos[0]], a, e1, e2)
    if abs(single - direct) > 1e-9 * abs(direct):
        failures.append(f"single off-centre charge {single:.6f} vs direct sum {direct:.6f}")
    for f in failures:
        print("kirkwood check FAILED:", f, file=sys.stderr)
    if not failures:
        print(f"kirkwood checks passed (Born a=3: {born:.3f} kJ/mol; 3 charges: {w1:.3f} kJ/mol)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(_check())
