"""The rig in the Python API: parts, skeleton and skin weights of analyze's result."""

import numpy as np
import pytest

import junctura
from test_analyze_api import capsule_figure


@pytest.fixture(scope="module")
def figure():
    return capsule_figure()


@pytest.fixture(scope="module")
def result(figure):
    v, t = figure
    return junctura.analyze(v, t)


def test_a_body_with_one_limb_has_two_parts_and_a_chain(figure, result):
    v, t = figure
    assert len(result.junctions) == 1
    assert result.part_per_face.shape == (len(t),) and result.part_per_face.dtype == np.int32
    assert len(result.parts) == 2
    assert sum(p.face_count for p in result.parts) == len(t)
    body, limb = result.junctions[0].parts
    assert body != limb
    # The limb (z up to 3.5) is the smaller part, above the junction.
    assert result.parts[limb].area < result.parts[body].area
    assert result.parts[limb].center[2] > result.junctions[0].center[2] > result.parts[body].center[2]
    sk = result.skeleton
    assert sk.names[0] == "root" and sk.parents[0] == -1
    assert sk.joints.shape == (len(sk.names), 3)
    assert "joint_00" in sk.names and "joint_00_tip" in sk.names
    tip = sk.joints[sk.names.index("joint_00_tip")]
    # Where the limb's end segment begins (a rigger's last joint): at least two limb radii
    # (0.6) and at most 40 % of the limb (from z 0.95 to 3.5) inside its end.
    assert 3.5 - 0.4 * (3.5 - 0.95) < tip[2] < 3.5 - 0.6, tip
    assert sk.root_part == body
    assert sk.bones.shape == (len(sk.bone_names), 2)
    for (head, tail), parent in zip(sk.bones, sk.bone_parents):
        assert sk.parents[tail] == head
        assert parent == -1 or sk.bones[parent][0] == sk.parents[head]


def test_skin_weights_sum_to_one_with_four_influences_at_most(figure, result):
    v, _ = figure
    assert result.skin_bones.shape == (len(v), 4) and result.skin_weights.shape == (len(v), 4)
    np.testing.assert_allclose(result.skin_weights.sum(axis=1), 1.0, atol=1e-5)
    used = result.skin_bones >= 0
    assert np.all(result.skin_weights[~used] == 0) and np.all(result.skin_weights[used] > 0)
    assert result.skin_bones.max() < len(result.skeleton.bone_names)
    # Half and half on the loop: some vertex of the junction's band blends two bones.
    j = result.junctions[0]
    top = j.vertices[j.weights == 1.0]
    assert np.any(used[top, 1])


def test_the_root_part_can_be_chosen_and_a_bad_one_names_the_argument(figure, result):
    v, t = figure
    limb = int(result.junctions[0].parts[1])
    other = junctura.analyze(v, t, root_part=limb)
    assert other.skeleton.root_part == limb
    np.testing.assert_array_equal(other.part_per_face, result.part_per_face)
    with pytest.raises(junctura.JuncturaError, match="root_part"):
        junctura.analyze(v, t, root_part=7)
    with pytest.raises(junctura.JuncturaError, match="root_part"):
        junctura.analyze(v, t, root_part=-3)


def test_extract_junctions_gives_the_same_rig(figure, result):
    v, t = figure
    again = junctura.extract_junctions(v, t, result.shape_radius, result.descriptor)
    np.testing.assert_array_equal(again.part_per_face, result.part_per_face)
    np.testing.assert_array_equal(again.skeleton.joints, result.skeleton.joints)
    np.testing.assert_array_equal(again.skin_weights, result.skin_weights)
    assert "Skeleton(joints=" in repr(result.skeleton) and "Part(index=0" in repr(result.parts[0])
