#!/usr/bin/env python3
"""Derives the mechanical response (modes, mobility) of the corridor's and the lab's surfaces and
writes them into assets/scenes/corridor.json and lab.json, touching only the "modes" and
"mobility_m_s_per_pa" entries (the geometry is other people's). Model (docs/scene-format.md, "Velocity output"):

  mass law        Y(f) = 2 / (2 pi f m_s)   (m/s)/Pa: a panel of surface mass m_s (kg/m^2) under
                  the blocked (doubled) pressure 2p of sound at normal incidence, above its
                  fundamental. The sound arrives from the talker in front of these surfaces.
  fundamental     a 2nd-order band-pass at f1 with quality Q1 and peak gain 2 Q1 / (2 pi f1 m_s):
                  its high-frequency tail gain f1 / (Q1 f) is then exactly the mass law.
                  f1 from thin-plate theory, f11 = (pi / 2) sqrt(D / m_s) (1/a^2 + 1/b^2),
                  D = E h^3 / (12 (1 - nu^2)), for the panel sizes of the scene.
  in-band modes   peaks over the mass law at f of about (16 / pi^2) Q phi / (m n) for the (m, n)
                  modes of a plate under uniform pressure (phi: mode shape at the spot);
                  with Q 10-30 and m n of 5-15 for the modes in 100-1500 Hz that is 2-6x:
                  we take 3x for sheet metal / boards and 2x for masonry (heavily damped).
  mobility_m_s_per_pa (a frequency-independent part) is 0: no physical mechanism gives one.
Run: python3 scripts/make-surface-response.py [--check: exit 1 if a scene would change]
"""
import math, re, sys, pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent
SCENES = ROOT / "assets" / "scenes"


def plate_f11(E, h, nu, rho, a, b, clamped=1.0):
    D = E * h**3 / (12 * (1 - nu**2))
    m = rho * h
    return clamped * math.pi / 2 * math.sqrt(D / m) * (1 / a**2 + 1 / b**2), m


def mass_law(f, m_s):
    return 2.0 / (2 * math.pi * f * m_s)


def response(m_s, f1, q1, extra):
    """extra: [(f, q, peak factor over the mass law)]"""
    modes = [(f1, q1, 2 * q1 / (2 * math.pi * f1 * m_s))]
    modes += [(f, q, k * mass_law(f, m_s)) for f, q, k in extra]
    return modes


# Masonry walls: 150 mm hollow concrete block, plastered, ~200 kg/m^2; the corridor's 2.6 x 2.8 m
# panels bonded into the structure (clamped edges, about 1.8x the simply supported f11 of ~52 Hz
# with E ~10 GPa): f1 ~95 Hz; losses into the connected structure: Q ~5.
f_wall, _ = plate_f11(10e9, 0.15, 0.2, 200 / 0.15, 2.6, 2.8, clamped=1.8)
WALL = response(200.0, 95.0, 5.0, [(310.0, 8.0, 2.0)])
# Floor and ceiling: 150 mm concrete slab, 360 kg/m^2, one-way span 2.6 m (E 30 GPa: 36 Hz simply
# supported, ~80 Hz clamped), Q ~5.
SLAB = response(360.0, 80.0, 5.0, [])
# Metal box (L3): 1.0 mm sheet steel, 7.85 kg/m^2, front face 0.5 x 0.7 m: f11 15 Hz simply
# supported; the enclosed air (0.105 m^3) adds a spring rho c^2 A / V = 4.7e5 Pa/m:
# f1 = sqrt(s / m_s + (2 pi 15)^2) / 2 pi ~ 42 Hz. Q 8 (seams, ribs).
f_box, m_box = plate_f11(2.1e11, 1.0e-3, 0.3, 7850, 0.5, 0.7)
s_air = 1.2 * 343.0**2 * (0.5 * 0.7) / (0.5 * 0.7 * 0.3)
f1_box = math.sqrt(s_air / m_box + (2 * math.pi * f_box) ** 2) / (2 * math.pi)
BOX = response(m_box, round(f1_box), 8.0, [(240.0, 18.0, 3.0), (610.0, 25.0, 3.0),
                                           (1350.0, 30.0, 3.0)])
# Chalkboard (L8): 12 mm MDF-like board, 9 kg/m^2, 0.9 x 0.8 m, E 3.5 GPa: f11 ~35 Hz, Q 10.
f_cb, m_cb = plate_f11(3.5e9, 0.012, 0.3, 750, 0.9, 0.8)
CHALK = response(m_cb, round(f_cb), 10.0, [(140.0, 10.0, 3.0), (380.0, 12.0, 3.0)])
# Wooden cabinet (L9): 18 mm particle board, 11.7 kg/m^2, face 0.55 x 1.7 m, E 3 GPa: ~67 Hz, Q 12.
f_cab, m_cab = plate_f11(3.0e9, 0.018, 0.3, 650, 0.55, 1.7)
CABINET = response(m_cab, round(f_cab), 12.0, [(160.0, 12.0, 3.0), (520.0, 15.0, 3.0)])
# Doors: hollow-core, two 3 mm hardboard skins 35 mm apart, ~12 kg/m^2, 0.95 x 2.05 m: sandwich
# D ~ E t d^2 / 2 = 5.5e3 N m: f11 ~45 Hz, Q 8.
D_door = 3e9 * 0.003 * 0.035**2 / 2
f_door = math.pi / 2 * math.sqrt(D_door / 12.0) * (1 / 0.95**2 + 1 / 2.05**2)
DOOR = response(12.0, round(f_door), 8.0, [(110.0, 8.0, 3.0), (330.0, 10.0, 3.0)])
# Mirror (L2): 5 mm glass glued to the end wall: moves with the wall, plus a local pane mode.
MIRROR = WALL + [(650.0, 25.0, 3e-06)]

BY_ID = {1: WALL, 2: WALL, 3: WALL, 4: WALL, 5: WALL, 6: SLAB, 7: SLAB, 8: MIRROR, 9: BOX,
         10: CHALK, 12: CABINET, 13: DOOR, 14: DOOR, 15: DOOR, 16: DOOR,
         17: WALL,  # paper poster on the wall
         18: WALL}  # skirting board on the wall
# 11 (the chalkboard's steel stand) keeps its hand-set mode: a tube, not a panel.


def board(a, b, q=12.0, extra=()):
    """A 12 mm board (whiteboard, target board: 9 kg/m^2, E 3.5 GPa) of a x b m on a frame."""
    f, m = plate_f11(3.5e9, 0.012, 0.3, 750, a, b)
    return response(m, round(f), q, list(extra))


def lab_response(sid, name, size):
    """The lab's surfaces by name (lab.json)."""
    if "wall" in name or "building" in name:
        return WALL
    if any(k in name for k in ("ceiling", "floor", "ground")):
        return SLAB
    if name.startswith("whiteboard ("):
        # 1.5 x 1.0 m: f11 ~18 Hz; its former in-band modes kept at 3x the mass law.
        return board(size[0], size[1], 10.0, [(120.0, 10.0, 3.0), (340.0, 14.0, 3.0)])
    if name.startswith("target board") or name.startswith("retro tape"):
        return None  # resolved below: the tape moves with its board
    return "keep"


def fmt(x):
    return f"{x:.3g}".replace("e-0", "e-")


def modes_text(modes, indent):
    items = [f'{{"frequency_hz": {f:.1f}, "q": {q:.1f}, "gain": {fmt(g)}}}' for f, q, g in modes]
    if len(items) == 1:
        return f'"modes": [{items[0]}],'
    inner = (",\n" + indent + "  ").join(items)
    return f'"modes": [\n{indent}  {inner}\n{indent}],'


def rewrite(path, by_id):
    text = path.read_text()
    out, pos = [], 0
    # Each surface object: from its "id" line to its "mobility_m_s_per_pa" line, never across
    # another "id" (surfaces without modes are skipped).
    pat = re.compile(r'("id": (\d+),(?:(?!"id":).)*?)("modes": \[.*?\],)(\s*)'
                     r'"mobility_m_s_per_pa": [0-9.e+-]+', re.S)
    surfaces_at = text.index('"surfaces"')
    people_at = text.index('"people"')
    for m in pat.finditer(text, surfaces_at, people_at):
        sid = int(m.group(2))
        if sid not in by_id:
            continue
        indent = re.search(r'\n(\s*)"modes"', text[m.start():m.end()]).group(1)
        out.append(text[pos:m.start(3)])
        out.append(modes_text(by_id[sid], indent) + m.group(4) + '"mobility_m_s_per_pa": 0.0')
        pos = m.end()
    out.append(text[pos:])
    return text, "".join(out)


def lab_by_id(path):
    import json
    scene = json.loads(path.read_text())
    by_id, boards = {}, {}
    for sf in scene["surfaces"]:
        r = lab_response(sf["id"], sf["name"], sf.get("size", [1, 1, 1]))
        if r is None:
            dist = sf["name"].split()[-2]
            if sf["name"].startswith("target board"):
                boards[dist] = board(sf["size"][0], sf["size"][1])
            by_id[sf["id"]] = dist
        elif r != "keep":
            by_id[sf["id"]] = r
    return {k: (boards[v] if isinstance(v, str) else v) for k, v in by_id.items()}


def main():
    jobs = [(SCENES / "corridor.json", BY_ID), (SCENES / "lab.json", None)]
    changed = False
    for path, by_id in jobs:
        old, new = rewrite(path, by_id if by_id is not None else lab_by_id(path))
        changed |= old != new
        if "--check" not in sys.argv:
            path.write_text(new)
    if "--check" in sys.argv:
        sys.exit(1 if changed else 0)
    for name, r in [("wall", WALL), ("slab", SLAB), ("box", BOX), ("chalkboard", CHALK),
                    ("cabinet", CABINET), ("door", DOOR), ("whiteboard", board(1.5, 1.0)),
                    ("target board 0.39 m", board(0.39, 0.39))]:
        print(name, [(f, q, fmt(g)) for f, q, g in r])
    print(f"wall f11 clamped estimate {f_wall:.0f} Hz; box f11 {f_box:.1f} Hz, "
          f"with air {f1_box:.1f} Hz; chalkboard {f_cb:.1f}; cabinet {f_cab:.1f}; door {f_door:.1f}")


if __name__ == "__main__":
    main()
