# SPDX-License-Identifier: BSD-3-Clause
"""SerialChain from a URDF (built with urdfdom only): forward kinematics and the Jacobian against
finite differences of the forward kinematics."""

from pathlib import Path

import numpy as np
import pytest

import dmpfield as dm

pytestmark = pytest.mark.skipif(not dm.HAS_KINEMATICS, reason="built without urdfdom")


def test_forward_kinematics_and_jacobian(root: Path) -> None:
    chain = dm.SerialChain.from_urdf_file(str(root / "config" / "robots" / "iiwa14.urdf"))
    assert chain.num_joints == 7 and len(chain.joint_names) == 7
    assert chain.frame_names[0] == "iiwa_link_0" and chain.frame_names[-1] == "iiwa_link_ee"
    assert np.all(chain.lower_limits < chain.upper_limits) and chain.velocity_limits.shape == (7,)
    q = np.array([0.1, 0.5, -0.2, -1.2, 0.3, 0.8, 0.0])
    poses = chain.forward_kinematics(q)
    assert poses.shape == (chain.num_frames, 4, 4)
    np.testing.assert_allclose(poses[0], np.eye(4))
    tip = chain.frame_pose(q)
    np.testing.assert_array_equal(tip, poses[-1])
    np.testing.assert_allclose(tip[:3, :3].T @ tip[:3, :3], np.eye(3), atol=1e-12)
    J = chain.jacobian(q)
    assert J.shape == (6, 7)
    h = 1e-6
    for j in range(7):
        dq = np.zeros(7)
        dq[j] = h
        dp = (chain.frame_pose(q + dq)[:3, 3] - chain.frame_pose(q - dq)[:3, 3]) / (2 * h)
        np.testing.assert_allclose(J[:3, j], dp, atol=1e-7)
    with pytest.raises(ValueError, match=r"q: expected shape \(N,\)"):
        chain.forward_kinematics(np.zeros(6))
    with pytest.raises(ValueError, match="frame"):
        chain.frame_pose(q, 99)
    with pytest.raises(ValueError, match="missing.urdf"):
        dm.SerialChain.from_urdf_file("missing.urdf")


def test_chain_from_a_urdf_string_equals_the_file(root: Path) -> None:
    path = root / "config" / "robots" / "iiwa14.urdf"
    from_file = dm.SerialChain.from_urdf_file(str(path))
    from_text = dm.SerialChain.from_urdf_string(path.read_text(), "iiwa_link_0", "iiwa_link_ee")
    q = np.array([0.3, -0.4, 0.2, -1.0, 0.5, 0.6, -0.1])
    np.testing.assert_array_equal(from_text.forward_kinematics(q), from_file.forward_kinematics(q))
    with pytest.raises(ValueError):
        dm.SerialChain.from_urdf_string("<robot name='x'", "iiwa_link_0", "iiwa_link_ee")
