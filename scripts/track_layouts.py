#!/usr/bin/env python3
"""The shipped track layouts (scenarios/*.yaml, kind: segments), designed here.

    python3 scripts/track_layouts.py            # prints each layout's world.track section

Each layout is closed by construction (or open), then placed so that its bounding box's
centre sits at the default stadium's centre (0.58, 0) with its long axis turned as the
stadium's (100° in W), and checked against the tool workspace the loop uses (0.36..0.833 m
from axis 1). Curvature > 0 turns left; units m, rad, 1/m.
  eased       the stadium with clothoid easements: straight, clothoid 0 -> k, arc k, clothoid
              k -> 0, twice (a half that turns by pi, repeated, closes)
  figure8     two lobes of radius R through a level crossing at +-alpha (c sin(alpha) = R)
  kidney      mirror-symmetric about its short axis: a right-hand dent (negative curvature)
              between two end lobes and a long top arc; the top arc's length solved so that
              the half ends on the axis, turned by pi
  conveyor    open: straight, a quarter circle, straight (an object that never comes back)
"""
import math


def integrate(segments, x=0.0, y=0.0, th=0.0, step=1e-4):
    pts = [(x, y, th)]
    for seg in segments:
        length, k0 = seg[0], seg[1]
        k1 = seg[2] if len(seg) > 2 else k0
        n = max(1, int(math.ceil(length / step)))
        h = length / n
        for i in range(n):
            u0, u1 = i * h, (i + 1) * h
            um = 0.5 * (u0 + u1)
            k = k0 + (k1 - k0) * um / length
            thm = th + (k0 * (um - u0) + 0.5 * (k1 - k0) / length * (um * um - u0 * u0))
            x += h * math.cos(thm)
            y += h * math.sin(thm)
            th += k0 * h + 0.5 * (k1 - k0) / length * (u1 * u1 - u0 * u0)
            pts.append((x, y, th))
    return pts


def eased():
    k, lc = 1.0 / 0.13, 0.1
    la = (math.pi - k * lc) / k
    half = [(0.3, 0.0), (lc, 0.0, k), (la, k), (lc, k, 0.0)]
    return half + half, True


def figure8():
    r, a = 0.1, math.pi / 6
    c = r / math.sin(a)
    l = c * math.cos(a)
    arc = r * (math.pi + 2 * a)
    return [(l, 0.0), (arc, -1 / r), (2 * l, 0.0), (arc, 1 / r), (l, 0.0)], True, a


def kidney():
    # Half: from the dent's middle heading +x: dent (-k1 over l1), clothoid to the lobe, lobe
    # (k2), clothoid to the top, top arc (k3 over l3) to the axis. The lobe length sets the
    # turn to pi; the top arc's length is solved so that the half ends at x = 0.
    k1, l1, k2, k3, lc = 2.5, 0.08, 8.0, 2.2, 0.05

    def half(l3):
        turn_clothoids = 0.5 * (-k1 + k2) * lc + 0.5 * (k2 + k3) * lc
        l2 = (math.pi + k1 * l1 - turn_clothoids - k3 * l3) / k2
        return [(l1, -k1), (lc, -k1, k2), (l2, k2), (lc, k2, k3), (l3, k3)]

    lo, hi = 0.01, 0.5
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        x_end = integrate(half(mid))[-1][0]
        if x_end > 0:
            lo = mid
        else:
            hi = mid
    h = half(0.5 * (lo + hi))
    mirrored = [(s[0], s[2] if len(s) > 2 else s[1], s[1]) if len(s) > 2 else s for s in reversed(h)]
    # The full loop from the dent's middle: half, then the half mirrored (run backwards).
    segs = h + mirrored
    return segs, True


def conveyor():
    return [(0.8, 0.0), (math.pi / 2 * 0.3, 1 / 0.3), (0.8, 0.0)], False


def place(segments, th0=0.0):
    pts = integrate(segments, th=th0)
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    cx, cy = 0.5 * (min(xs) + max(xs)), 0.5 * (min(ys) + max(ys))
    # Long axis: the box's longer side; turn it to 100 deg in W about the box centre.
    long_x = (max(xs) - min(xs)) >= (max(ys) - min(ys))
    rot = math.radians(100) - (0.0 if long_x else math.pi / 2)
    c, s = math.cos(rot), math.sin(rot)
    centre = (0.58, 0.0)
    start = (centre[0] + c * (0 - cx) - s * (0 - cy), centre[1] + s * (0 - cx) + c * (0 - cy))
    world = [(centre[0] + c * (x - cx) - s * (y - cy), centre[1] + s * (x - cx) + c * (y - cy))
             for x, y, _ in pts]
    rho = [math.hypot(x, y) for x, y in world]
    return start, th0 + rot, min(rho), max(rho), pts[-1]


def show(name, segments, closed, th0=0.0):
    start, heading, rmin, rmax, end = place(segments, th0)
    length = sum(s[0] for s in segments)
    miss = math.hypot(end[0], end[1])
    print(f"# {name}: length {length:.3f} m, {rmin:.3f}..{rmax:.3f} m from axis 1,"
          f" closure miss {miss * 1e3:.4f} mm")
    print("  track:")
    print("    kind: segments")
    print(f"    closed: {'true' if closed else 'false'}")
    print(f"    start_W: [{start[0]:.6f}, {start[1]:.6f}, 0.01]")
    print(f"    start_heading_rad: {heading:.9f}")
    print("    segments:")
    for s in segments:
        if len(s) > 2:
            print(f"      - {{length_m: {s[0]:.9f}, curvature_1pm: {s[1]:.9f}, curvature_end_1pm: {s[2]:.9f}}}")
        else:
            print(f"      - {{length_m: {s[0]:.9f}, curvature_1pm: {s[1]:.9f}}}")


if __name__ == "__main__":
    s, c = eased()
    show("eased", s, c)
    s, c, a = figure8()
    show("figure8", s, c, a)
    s, c = kidney()
    show("kidney", s, c)
    s, c = conveyor()
    show("conveyor", s, c)
