"""The add-on's numpy-only modules: the cool-warm colour map and the nearest-point search."""

import importlib

import numpy as np
import pytest


@pytest.fixture
def nearest(installed):
    return importlib.import_module(f"{installed.__name__}.nearest")


def test_coolwarm_hits_morelands_published_anchors(installed):
    cm = installed.colormap
    srgb = np.round(cm.coolwarm_srgb(np.array([0.0, 0.5, 1.0])) * 255)
    # Moreland 2009, Table 1 (endpoints) and the neutral midpoint of the cool-warm map.
    np.testing.assert_array_equal(srgb, [[59, 76, 192], [221, 221, 221], [180, 4, 38]])


def test_coolwarm_linear_is_the_srgb_map_decoded_with_opaque_alpha(installed):
    cm = installed.colormap
    t = np.linspace(0, 1, 11)
    lin = cm.coolwarm_linear(t)
    assert lin.dtype == np.float32 and lin.shape == (11, 4)
    np.testing.assert_array_equal(lin[:, 3], 1.0)
    np.testing.assert_allclose(
        cm.linear_to_srgb(lin[:, :3]), cm.coolwarm_srgb(t), atol=1e-4
    )
    warmth = lin[:, 0] - lin[:, 2]
    # Cool (blue over red) below the middle, warm above it.
    assert (warmth[t < 0.5] < 0).all() and (warmth[t > 0.5] > 0).all()


def test_normalize_is_robust_and_total(installed):
    cm = installed.colormap
    v = np.concatenate([np.linspace(0, 1, 1000), [1e6, np.nan]])
    n = cm.normalize(v)
    assert n.min() == 0.0 and n.max() == 1.0 and n[-1] == 0.0
    assert n[500] == pytest.approx(
        0.5, abs=0.02
    )  # the outlier does not squash the rest
    np.testing.assert_array_equal(cm.normalize(np.full(5, 3.0)), 0.0)
    assert cm.normalize(np.array([])).shape == (0,)


@pytest.mark.parametrize(
    "n, m, cell", [(2000, 500, 0.05), (50, 300, 0.01), (1, 10, 0.3)]
)
def test_nearest_point_agrees_with_brute_force(nearest, n, m, cell):
    rng = np.random.default_rng(n)
    p = rng.normal(size=(n, 3))
    q = rng.normal(size=(m, 3)) * 1.5  # some queries far outside the points
    got = nearest.nearest_point(p, q, cell)
    d2 = ((q[:, None] - p[None]) ** 2).sum(2)
    np.testing.assert_allclose(d2[np.arange(m), got], d2.min(1))


def test_nearest_point_rejects_bad_input(nearest):
    with pytest.raises(ValueError, match="at least one point"):
        nearest.nearest_point(np.zeros((0, 3)), np.zeros((1, 3)), 0.1)
    with pytest.raises(ValueError, match="cell"):
        nearest.nearest_point(np.zeros((1, 3)), np.zeros((1, 3)), 0.0)


def _figure(chains):
    """A skeleton of a torso part (the root joint at (0, 0, 1)) with one two-joint chain
    per (start, tip) in `chains`, each its own part: joints, parents, part_of_joint."""
    joints, parents, parts = [[0.0, 0.0, 1.0]], [-1], [0]
    for k, (start, tip) in enumerate(chains, start=1):
        joints += [start, tip]
        parents += [0, len(joints) - 2]
        parts += [k, k]
    return np.array(joints), np.array(parents), np.array(parts)


def test_the_human_match_tells_raised_arms_from_a_head(installed):
    mm = importlib.import_module(f"{installed.__name__}.metarig_match")
    chains = [
        ([0.3, 0.0, 1.3], [0.5, 0.0, 1.9]),  # raised left arm, higher than the head
        ([-0.3, 0.0, 1.3], [-0.5, 0.0, 1.9]),  # raised right arm
        ([0.0, 0.0, 1.25], [0.0, 0.0, 1.6]),  # head
        ([0.15, 0.0, 0.7], [0.15, 0.0, 0.1]),  # legs
        ([-0.15, 0.0, 0.7], [-0.15, 0.0, 0.1]),
    ]
    joints, parents, parts = _figure(chains)
    bones, missing = mm.match("HUMAN", joints, parents, parts, 0, [0.0, 0.0, 1.0])
    assert missing == []
    np.testing.assert_allclose(bones["upper_arm.L"][0], chains[0][0])
    np.testing.assert_allclose(bones["upper_arm.R"][0], chains[1][0])
    np.testing.assert_allclose(bones["spine.006"], [chains[2][0], chains[2][1]])
    np.testing.assert_allclose(bones["thigh.L"][0], chains[3][0])


def test_the_human_match_takes_no_t_pose_arm_for_a_leg(installed):
    mm = importlib.import_module(f"{installed.__name__}.metarig_match")
    chains = [
        ([0.3, 0.0, 1.3], [0.9, 0.0, 1.2]),  # T-pose arms, a little down
        ([-0.3, 0.0, 1.3], [-0.9, 0.0, 1.2]),
        ([0.15, 0.0, 0.7], [0.15, 0.0, 0.1]),  # one leg (the other hangs from it, or is missing)
    ]
    joints, parents, parts = _figure(chains)
    bones, missing = mm.match("HUMAN", joints, parents, parts, 0, [0.0, 0.0, 1.0])
    assert sorted(missing) == ["head", "leg.R"]
    np.testing.assert_allclose(bones["upper_arm.L"][0], chains[0][0])
    np.testing.assert_allclose(bones["upper_arm.R"][0], chains[1][0])
    np.testing.assert_allclose(bones["thigh.L"][0], chains[2][0])


def test_the_human_match_finds_both_legs_below_a_pelvis_piece(installed):
    mm = importlib.import_module(f"{installed.__name__}.metarig_match")
    chains = [
        ([0.3, 0.0, 1.3], [0.9, 0.0, 1.2]),  # arms
        ([-0.3, 0.0, 1.3], [-0.9, 0.0, 1.2]),
        ([0.0, 0.0, 1.25], [0.0, 0.0, 1.6]),  # head
    ]
    joints, parents, parts = _figure(chains)
    # A pelvis piece (part 4) leaves the torso; both legs (parts 5, 6) hang from it.
    pelvis = len(joints)
    legs = [([0.15, 0.0, 0.7], [0.15, 0.0, 0.1]), ([-0.15, 0.0, 0.7], [-0.15, 0.0, 0.1])]
    joints = np.vstack([joints, [[0.0, 0.0, 0.8]], [p for leg in legs for p in leg]])
    parents = np.concatenate([parents, [0, pelvis, pelvis + 1, pelvis, pelvis + 3]])
    parts = np.concatenate([parts, [4, 5, 5, 6, 6]])
    assert len(mm.chains_from(joints, parents, parts, 0)) == 4
    bones, missing = mm.match("HUMAN", joints, parents, parts, 0, [0.0, 0.0, 1.0])
    assert missing == []
    np.testing.assert_allclose(bones["thigh.L"][0], legs[0][0])
    np.testing.assert_allclose(bones["thigh.R"][0], legs[1][0])
    np.testing.assert_allclose(bones["upper_arm.R"][0], chains[1][0])


def test_the_human_match_takes_the_torsos_neck_for_a_head_no_chain_leaves(installed):
    mm = importlib.import_module(f"{installed.__name__}.metarig_match")
    chains = [
        ([0.3, 0.0, 1.3], [0.9, 0.0, 1.2]),  # arms
        ([-0.3, 0.0, 1.3], [-0.9, 0.0, 1.2]),
        ([0.15, 0.0, 0.7], [0.15, 0.0, 0.1]),  # legs
        ([-0.15, 0.0, 0.7], [-0.15, 0.0, 0.1]),
    ]
    joints, parents, parts = _figure(chains)
    # The head is on the torso part: its neck and tip are torso joints.
    neck, tip = [0.0, 0.0, 1.45], [0.0, 0.0, 1.75]
    joints = np.vstack([joints, [neck, tip]])
    parents = np.concatenate([parents, [0, len(parents)]])
    parts = np.concatenate([parts, [0, 0]])
    names = ["root"] + [f"joint_{k}" for k in range(len(joints) - 3)] + ["neck", "neck_tip"]
    bones, missing = mm.match("HUMAN", joints, parents, parts, 0, [0.0, 0.0, 1.0])
    assert missing == ["head"] and "spine.006" not in bones
    bones, missing = mm.match("HUMAN", joints, parents, parts, 0, [0.0, 0.0, 1.0], names)
    assert missing == []
    np.testing.assert_allclose(bones["spine.006"], [neck, tip])
