"""Match junctura's skeleton to a Rigify metarig (numpy only, no bpy).

The junction graph says which chains leave the central part; their places say what
they are. In the mesh's object space, Z up and the character facing -Y (Blender's and
Rigify's convention; glTF and FBX imports arrive so):

- HUMAN: the torso is the part with at least five chains leaving it; the head's chain
  leaves highest and points up and has no mirror image (two raised arms do), the legs'
  two leave lowest and point down (more than 30 degrees below the horizontal: a T-pose
  arm does not), the arms are the two left that are most nearly each other's mirror
  image across the middle (else the two with the largest sideways reach); left is +X
  (Rigify's `.L`).
- QUADRUPED: the torso has at least five chains (four legs and a head; a tail if there
  is one); the legs are the four that point down, front and back by Y (the head is at -Y),
  the head is the chain left that leaves farthest forward, a tail the one farthest back.

Along a chain (its joints from the junction to the tip, following the largest branch),
the inner joints nearest 50 % and 85 % of its length are the elbow or knee and the wrist
or ankle; where a chain has none there, the points at those lengths stand in. `match`
returns the target head and tail of each metarig bone it places, and the names of the
chains it could not find; the caller leaves the other bones where Rigify put them,
scaled to the character.
"""

import numpy as np

UP = np.array([0.0, 0.0, 1.0])
# Two chains are a pair of arms when their starts and tips, one mirrored across the
# middle, lie within this share of their reach of each other.
MIRROR_TOLERANCE = 1.0
FORWARD = np.array([0.0, -1.0, 0.0])
# A leg's tip lies below its start by at least this share of its reach (30 degrees below
# the horizontal).
LEG_DROP = 0.5


def _tree(parents):
    """Children per joint, and how many joints lie below each."""
    parents = np.asarray(parents)
    n = len(parents)
    children = [[] for _ in range(n)]
    for c, p in enumerate(parents):
        if p >= 0:
            children[p].append(c)
    below = np.zeros(n, dtype=np.int64)
    for c in range(n):
        p = parents[c]
        while p >= 0:
            below[p] += 1
            p = parents[p]
    return children, below


def _follow(start, children, below):
    """The joints from `start` to a tip, following the child with the most joints below."""
    chain = [start]
    while children[chain[-1]]:
        chain.append(max(children[chain[-1]], key=lambda k: (below[k], -k)))
    return chain


def chains_from(skeleton_joints, parents, part_of_joint, torso):
    """The chains leaving part `torso`: lists of joint indices, each from the joint that
    leads out of the torso to a tip, following the child with the most joints below."""
    children, below = _tree(parents)
    out = []
    for c, p in enumerate(parents):
        if p < 0 or part_of_joint[c] == torso or part_of_joint[p] != torso:
            continue
        out.append(_follow(c, children, below))
    return out


def _points_down(chain, joints):
    start, tip = joints[chain[0]], joints[chain[-1]]
    return (tip - start) @ UP < -LEG_DROP * np.linalg.norm(tip - start)


def split_pelvis(chains, parents, joints, centre):
    """`chains` with every chain that branches into two legs (a pelvis modelled as a piece
    of its own, both legs hanging from it: two sub-chains that point down and mirror each
    other across the middle, at its first branching joint) replaced by those two."""
    children, below = _tree(parents)
    out = []
    for chain in chains:
        legs = None
        for j in chain[:-1]:
            if len(children[j]) < 2:
                continue
            downs = [s for s in (_follow(c, children, below) for c in children[j]) if _points_down(s, joints)]
            pair = _mirror_pair(range(len(downs)), downs, joints, centre) if len(downs) >= 2 else None
            legs = [downs[k] for k in pair] if pair else None
            break
        out.extend(legs or [chain])
    return out


def torso_part(parents, part_of_joint, root_part):
    """The part most chains leave (the root's when tied)."""
    counts = {}
    for c, p in enumerate(parents):
        if p >= 0 and part_of_joint[p] != part_of_joint[c]:
            counts[part_of_joint[p]] = counts.get(part_of_joint[p], 0) + 1
    if not counts:
        return root_part
    best = max(counts.values())
    return root_part if counts.get(root_part, 0) == best else max(counts, key=counts.get)


def along(points, fraction):
    """The point at `fraction` of a polyline's length."""
    points = np.asarray(points, dtype=np.float64)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    total = seg.sum()
    if total <= 0:
        return points[0].copy()
    target = fraction * total
    acc = 0.0
    for k, s in enumerate(seg):
        if acc + s >= target:
            t = (target - acc) / s if s > 0 else 0.0
            return points[k] + t * (points[k + 1] - points[k])
        acc += s
    return points[-1].copy()


def split_chain(points):
    """(start, middle, end-joint, tip) of a limb: the middle and end joints are the inner
    joints nearest 50 % and 85 % of the length, or the points there."""
    points = np.asarray(points, dtype=np.float64)
    seg = np.linalg.norm(np.diff(points, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)]) / max(seg.sum(), 1e-12)
    inner = list(range(1, len(points) - 1))

    def pick(fraction, after):
        cands = [k for k in inner if k > after and abs(cum[k] - fraction) < 0.2]
        if cands:
            k = min(cands, key=lambda k: abs(cum[k] - fraction))
            return points[k], k
        return along(points, fraction), after

    mid, k = pick(0.5, 0)
    end, _ = pick(0.85, k)
    return points[0], mid, end, points[-1]


def _classify_human(chains, joints, centre):
    starts = np.array([joints[c[0]] for c in chains])
    tips = np.array([joints[c[-1]] for c in chains])
    height = (starts - centre) @ UP
    pointing = (tips - starts) @ UP
    left = list(range(len(chains)))
    found = {}
    ups = [k for k in left if pointing[k] > 0]
    # Two raised arms point up as well: a head has no mirror image.
    raised = _mirror_pair(ups, chains, joints, centre) or []
    ups = [k for k in ups if k not in raised]
    if ups:
        found["head"] = max(ups, key=lambda k: (height[k], pointing[k]))
        left.remove(found["head"])
    # A leg points down, not sideways: its tip lies below its start by at least
    # LEG_DROP of its reach (a T-pose arm's does not; an A-pose arm's may, but starts
    # higher than the legs).
    downs = sorted([k for k in left if _points_down(chains[k], joints)], key=lambda k: height[k])[:2]
    _sides(found, "leg", downs, starts)
    for k in downs:
        left.remove(k)
    arms = _mirror_pair(left, chains, joints, centre)
    if arms is None:
        arms = sorted(left, key=lambda k: -abs(starts[k][0] - centre[0]))[:2]
    _sides(found, "arm", arms, starts)
    return found


def _mirror_pair(candidates, chains, joints, centre):
    """The two chains, one on each side of the centre's X, that are most nearly each
    other's mirror image (start and tip mirrored across X = centre, over the reach of
    the longer), with a sideways reach of their own; None without such a pair. A tail, a
    weapon or a piece on one side has no twin on the other."""
    def mirrored(p):
        q = np.array(p, dtype=np.float64)
        q[0] = 2.0 * centre[0] - q[0]
        return q

    def reach(k):
        return float(np.linalg.norm(joints[chains[k][-1]] - joints[chains[k][0]]))

    best = None
    for a in candidates:
        for b in candidates:
            sa, sb = joints[chains[a][0]], joints[chains[b][0]]
            if not (sa[0] > centre[0] > sb[0]):
                continue
            ta, tb = joints[chains[a][-1]], joints[chains[b][-1]]
            scale = max(reach(a), reach(b), 1e-12)
            cost = (np.linalg.norm(sa - mirrored(sb)) + np.linalg.norm(ta - mirrored(tb))) / scale
            # Both must leave sideways: their starts at least a tenth of their reach off the
            # middle (a neck or a tail sits on it).
            off = min(sa[0] - centre[0], centre[0] - sb[0]) / scale
            if off < 0.1:
                continue
            if best is None or cost < best[0]:
                best = (cost, a, b)
    if best is None or best[0] > MIRROR_TOLERANCE:
        return None
    return [best[1], best[2]]


def _sides(found, name, pair, starts):
    """A pair of chains as `name.L` (the one farther along +X) and `name.R`; a single
    chain by the side it is on."""
    if len(pair) == 2:
        a, b = sorted(pair, key=lambda k: -starts[k][0])
        found[f"{name}.L"], found[f"{name}.R"] = a, b
    elif len(pair) == 1:
        found[f"{name}.L" if starts[pair[0]][0] >= 0 else f"{name}.R"] = pair[0]


def _classify_quadruped(chains, joints, centre):
    starts = np.array([joints[c[0]] for c in chains])
    tips = np.array([joints[c[-1]] for c in chains])
    pointing = (tips - starts) @ UP
    left = list(range(len(chains)))
    found = {}
    legs = sorted([k for k in left if pointing[k] < 0], key=lambda k: pointing[k])[:4]
    fwd = (starts - centre) @ FORWARD
    legs.sort(key=lambda k: -fwd[k])
    if len(legs) == 4:
        _sides(found, "front_leg", legs[:2], starts)
        _sides(found, "leg", legs[2:], starts)
    else:
        _sides(found, "leg", legs[:2], starts)
    for k in legs:
        left.remove(k)
    if left:
        found["head"] = max(left, key=lambda k: fwd[k])
        left.remove(found["head"])
    if left:
        found["tail"] = min(left, key=lambda k: fwd[k])
    return found


def match(kind, joints, parents, part_of_joint, root_part, part_centre, names=None):
    """Target (head, tail) per metarig bone name, and the chains not found.

    `kind` is "HUMAN" or "QUADRUPED"; `joints` (J, 3), `parents` (J,), `part_of_joint`
    (J,) are the skeleton's; `part_centre` is the torso part's centre, or None for the
    root joint. With the joints' `names`, a human whose head no chain leaves (no
    junction at the neck) takes the torso's `neck` and `neck_tip` joints for it.
    """
    joints = np.asarray(joints, dtype=np.float64)
    torso = torso_part(parents, part_of_joint, root_part)
    chains = chains_from(joints, parents, part_of_joint, torso)
    centre = joints[0] if part_centre is None else np.asarray(part_centre, float)
    if kind == "HUMAN":
        chains = split_pelvis(chains, parents, joints, centre)
    classify = _classify_human if kind == "HUMAN" else _classify_quadruped
    found = classify(chains, joints, centre) if chains else {}
    pts = {name: joints[chains[k]] for name, k in found.items()}
    if kind == "HUMAN" and "head" not in pts and names is not None and {"neck", "neck_tip"} <= set(names):
        pts["head"] = joints[[list(names).index("neck"), list(names).index("neck_tip")]]
    wanted = (
        ["head", "arm.L", "arm.R", "leg.L", "leg.R"]
        if kind == "HUMAN"
        else ["head", "front_leg.L", "front_leg.R", "leg.L", "leg.R"]
    )
    missing = [w for w in wanted if w not in pts]
    bones = {}
    if kind == "HUMAN":
        _human_bones(bones, pts, centre)
    else:
        _quadruped_bones(bones, pts, centre)
    return bones, missing


def _limb(bones, names, points, extra_toe=False, bend=None):
    a, b, c, d = split_chain(points)
    # Rigify's limbs bend in the plane of their first two bones: a straight chain has none,
    # so its middle joint is nudged the way the joint bends (elbows back, knees forward).
    if bend is not None:
        span = c - a
        length = np.linalg.norm(span)
        if length > 0:
            u = span / length
            off = (b - a) - ((b - a) @ u) * u
            if np.linalg.norm(off) < 0.02 * length:
                hint = np.asarray(bend, dtype=np.float64)
                hint = hint - (hint @ u) * u
                if np.linalg.norm(hint) > 1e-9:
                    b = b + 0.03 * length * hint / np.linalg.norm(hint)
    bones[names[0]] = (a, b)
    bones[names[1]] = (b, c)
    bones[names[2]] = (c, d)
    if extra_toe:
        length = np.linalg.norm(d - c)
        toe_dir = FORWARD - (FORWARD @ UP) * UP
        bones[names[3]] = (d, d + 0.5 * length * toe_dir)


def _human_bones(bones, pts, centre):
    for side in ("L", "R"):
        if f"arm.{side}" in pts:
            p = pts[f"arm.{side}"]
            _limb(
                bones,
                [f"upper_arm.{side}", f"forearm.{side}", f"hand.{side}"],
                p,
                bend=-FORWARD,
            )
            base = p[0].copy()
            base[0] = centre[0] + 0.15 * (p[0][0] - centre[0])
            bones[f"shoulder.{side}"] = (base, p[0])
        if f"leg.{side}" in pts:
            p = pts[f"leg.{side}"]
            _limb(
                bones,
                [f"thigh.{side}", f"shin.{side}", f"foot.{side}", f"toe.{side}"],
                p,
                extra_toe=True,
                bend=FORWARD,
            )
    hips = [pts[k][0] for k in ("leg.L", "leg.R") if k in pts]
    shoulders = [pts[k][0] for k in ("arm.L", "arm.R") if k in pts]
    if hips and shoulders:
        h = np.mean(hips, axis=0)
        s = np.mean(shoulders, axis=0)
        h[:2] = s[:2] = centre[:2]
        for i, name in enumerate(["spine", "spine.001", "spine.002", "spine.003"]):
            bones[name] = (h + (s - h) * i / 4, h + (s - h) * (i + 1) / 4)
        if "head" in pts:
            n0, top = pts["head"][0], pts["head"][-1]
            bones["spine.004"] = (s, s + 0.5 * (n0 - s))
            bones["spine.005"] = (s + 0.5 * (n0 - s), n0)
            bones["spine.006"] = (n0, top)


def _quadruped_bones(bones, pts, centre):
    for side in ("L", "R"):
        if f"front_leg.{side}" in pts:
            p = pts[f"front_leg.{side}"]
            _limb(
                bones,
                [f"front_thigh.{side}", f"front_shin.{side}", f"front_foot.{side}", f"front_toe.{side}"],
                p,
                extra_toe=True,
                bend=-FORWARD,
            )
            base = p[0] + 0.3 * (centre - p[0])
            bones[f"shoulder.{side}"] = (base, p[0])
        if f"leg.{side}" in pts:
            p = pts[f"leg.{side}"]
            _limb(
                bones,
                [f"thigh.{side}", f"shin.{side}", f"foot.{side}", f"toe.{side}"],
                p,
                extra_toe=True,
                bend=FORWARD,
            )
    back = [pts[k][0] for k in ("leg.L", "leg.R") if k in pts]
    front = [pts[k][0] for k in ("front_leg.L", "front_leg.R") if k in pts]
    if back and front:
        h, c = np.mean(back, axis=0), np.mean(front, axis=0)
        h[0] = c[0] = centre[0]
        h[2] = c[2] = max(h[2], c[2], centre[2])
        # Rigify's spine.004 is the hips, pointing forward; spine.005-.008 reach the
        # chest, spine.003 to spine the tail, spine.009-.011 the neck and head.
        hips_end = h + 0.2 * (c - h)
        bones["spine.004"] = (h, hips_end)
        for i, name in enumerate(["spine.005", "spine.006", "spine.007", "spine.008"]):
            bones[name] = (hips_end + (c - hips_end) * i / 4, hips_end + (c - hips_end) * (i + 1) / 4)
        if "tail" in pts:
            t = np.vstack([h, pts["tail"]])
            for i, name in enumerate(["spine.003", "spine.002", "spine.001", "spine"]):
                bones[name] = (along(t, i / 4), along(t, (i + 1) / 4))
        if "head" in pts:
            p = pts["head"]
            bones["spine.009"] = (c, p[0])
            bones["spine.010"] = (p[0], along(p, 0.5))
            bones["spine.011"] = (along(p, 0.5), p[-1])
