#!/usr/bin/env python3
"""Counts the work of incremental sweeps for the lhist local histograms.

A sweep along x updates a running histogram by the stencil K(u - e_x) - K(u)
of its kernel K; it pays off only when that stencil has far fewer non-zero
entries than the kernel has offsets (the direct evaluation's work). Kernels
counted here (docs/methods/lhist-preprocessing.md, section 1):

  halfball  the forward hemisphere for one fixed gradient direction, with
            weights quantised to geometric shells (ratio q) beyond an exact
            near field of radius 3, plus the full ball's stencil (the
            backward side is full minus forward).
  sectors   the far field cut into M lunes around the sweep axis (free: a
            lune is invariant under x shifts) times P polar bands; a sector
            that the gradient plane cuts is evaluated directly (exactly),
            the others come from their running sector histograms. Cost =
            stencil + directly evaluated straddlers + combining the sectors
            (K x 256 bins / 4 lanes).

Plain Python (no numpy): python3 lhist-sweep-count.py [radii...]
"""
import math
import random
import sys

NEAR = 3  # exact near field radius (d_min units)


def shells(r, q):
    edges = [NEAR]
    while edges[-1] < r:
        edges.append(edges[-1] * q)
    return edges


def level(edges, d):
    lvl = 0
    while edges[lvl + 1] < d:
        lvl += 1
    return lvl


def stencil(keys, useful):
    entries = 0
    for (x, y, z), k in keys.items():
        previous = keys.get((x - 1, y, z))
        if previous != k:
            entries += useful(k) + useful(previous)
    return entries


def box(r):
    reach = r + 1
    for x in range(-reach, reach + 1):
        for y in range(-reach, reach + 1):
            for z in range(-reach, reach + 1):
                yield x, y, z


def halfball(r, q, g):
    edges = shells(r, q)
    norm = math.sqrt(sum(c * c for c in g))
    g = [c / norm for c in g]
    forward, full = {}, {}
    for x, y, z in box(r):
        d = math.sqrt(x * x + y * y + z * z)
        if d <= NEAR or d > r + 1e-9:
            forward[(x, y, z)] = full[(x, y, z)] = None
            continue
        side = x * g[0] + y * g[1] + z * g[2]
        side = 2 if side > 1e-6 * d else (0 if side < -1e-6 * d else 1)
        forward[(x, y, z)] = (level(edges, d), side)
        full[(x, y, z)] = level(edges, d)
    far = sum(1 for v in full.values() if v is not None)
    cost = stencil(forward, lambda k: k is not None and k[1] > 0)
    cost += stencil(full, lambda k: k is not None)
    return far, cost


def sectors(r, q, lunes, bands, samples=200):
    edges = shells(r, q)
    keys, members = {}, {}
    for x, y, z in box(r):
        d = math.sqrt(x * x + y * y + z * z)
        if d <= NEAR or d > r + 1e-9:
            keys[(x, y, z)] = None
            continue
        band = min(bands - 1, int((x / d + 1) / 2 * bands))
        lune = int((math.atan2(z, y) + math.pi) / (2 * math.pi) * lunes) % lunes
        keys[(x, y, z)] = (level(edges, d), band * lunes + lune)
        members.setdefault(band * lunes + lune, []).append((x / d, y / d, z / d))
    cones = []
    for directions in members.values():
        c = [sum(a[i] for a in directions) for i in range(3)]
        n = math.sqrt(sum(t * t for t in c))
        c = [t / n for t in c]
        dot = lambda a: max(-1.0, min(1.0, sum(c[i] * a[i] for i in range(3))))
        cones.append((c, max(math.acos(dot(a)) for a in directions), len(directions)))
    random.seed(1)
    straddling = 0
    for _ in range(samples):
        g = [random.gauss(0, 1) for _ in range(3)]
        n = math.sqrt(sum(t * t for t in g))
        g = [t / n for t in g]
        for c, alpha, count in cones:
            if abs(sum(c[i] * g[i] for i in range(3))) <= math.sin(alpha) + 1e-6:
                straddling += count
    far = sum(1 for v in keys.values() if v is not None)
    combine = len(cones) * 256 / 4
    return far, stencil(keys, lambda k: k is not None), straddling / samples, combine


def main():
    radii = [int(a) for a in sys.argv[1:]] or [8, 12, 20]
    near = sum(1 for x, y, z in box(NEAR) if 0 < x * x + y * y + z * z <= NEAR * NEAR)
    print("halfball: fixed gradient class, shells ratio q; gain = direct / sweep work")
    for r in radii:
        for q in (1.25, 1.5, 2.0):
            gains = []
            for g in ((1, 0, 0), (0, 0, 1), (1, 1, 1), (1, 2, 3)):
                far, cost = halfball(r, q, g)
                gains.append((far + near) / (cost + near))
            print(f"  r={r:2d} q={q}: gain {min(gains):.2f}-{max(gains):.2f}")
    print("sectors: exact gradient plane (straddling sectors evaluated directly), q = 1.5")
    for r in radii:
        for lunes, bands in ((8, 4), (16, 8), (24, 12), (32, 16)):
            far, cost, straddling, combine = sectors(r, 1.5, lunes, bands)
            total = cost + straddling + near + combine
            print(f"  r={r:2d} {lunes}x{bands} sectors: stencil {cost}, straddling "
                  f"{straddling:.0f}, combine {combine:.0f}: gain {(far + near) / total:.2f}")


if __name__ == "__main__":
    main()
