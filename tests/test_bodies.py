"""The bodies and the rotation come from the core (issue 21, no round trips): the plate
rotation of eq (2) against scipy's, the report's solids against the joint points and the link
geometry they are built from (collision.rs's module doc), and the workspace handle the sizing
and the feel summary run on, against the same computed at the workspace's points."""

import pickle

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import parahaptic as ph
from parahaptic import _core
from parahaptic.engine.mujoco_model import rot_xyz
from parahaptic.report.meshes import body_solids

from conftest import random_poses


def test_rotation_is_rot_x_rot_y_rot_z_of_scipy():
    """R = Rot(x, θx) Rot(y, θy) Rot(z, θz): scipy's intrinsic "XYZ" Euler angles."""
    for angles in random_poses(50, 4, scale=2.0)[:, 3:]:
        want = Rotation.from_euler("XYZ", angles).as_matrix()
        np.testing.assert_allclose(_core.rotation(tuple(angles)), want, rtol=0, atol=1e-15)
        np.testing.assert_allclose(rot_xyz(angles), want, rtol=0, atol=1e-15)


@pytest.mark.parametrize("lower_motor", ["vertical", "horizontal"])
def test_body_solids_are_built_on_the_joint_points(lower_motor):
    """Each capsule joins the joint points of its link (A-E, C-D, B-F, F-D) with the link's
    radius; the plate disc is centred on the plate, across z_T of scipy's rotation; the base
    disc spans z in [-thickness, 0]; the housings hang below B, vertical lower motors only."""
    dev = ph.Device(ph.Design.paper(), lower_motor=lower_motor, physical=ph.Physical.example())
    links = dev.physical.links
    poses = random_poses(40, 5, scale=0.5)
    poses = poses[dev.ik(poses).reachable][:10]
    assert len(poses) == 10
    ends = {"l1": (0, 4), "lever": (2, 3), "l3": (1, 5), "l4": (5, 3)}
    for pose in poses:
        pts = dev.leg_points(pose)
        solids = {s[0]: s[1:] for s in _core.body_solids(dev._inner, tuple(pose))}
        for leg in range(3):
            for stem, (a, b) in ends.items():
                kind, p, q, radius, _ = solids[f"{stem}_{leg + 1}"]
                assert kind == "capsule" and radius == getattr(links, stem)
                np.testing.assert_allclose([p, q], pts[leg, [a, b]], atol=1e-15)
            housing = solids.get(f"motor_{leg + 1}")
            if lower_motor == "vertical":
                kind, c, axis, radius, half = housing
                np.testing.assert_allclose(c, pts[leg, 1] - [0, 0, links.motor_length / 2])
                assert (radius, 2 * half) == (links.motor_radius, links.motor_length)
            else:
                assert housing is None
        kind, c, axis, radius, half = solids["plate"]
        np.testing.assert_allclose(c, pose[:3], atol=1e-15)
        z_t = Rotation.from_euler("XYZ", pose[3:]).as_matrix()[:, 2]
        np.testing.assert_allclose(axis, z_t, atol=1e-15)
        assert (radius, 2 * half) == (links.plate_radius, links.plate_thickness)
        kind, c, axis, radius, half = solids["base"]
        assert (c[2] - half, c[2] + half, radius) == (-links.base_thickness, 0.0, links.base_radius)
        meshes = body_solids(dev, pose)
        assert set(meshes) == set(solids) and all(m[0] == "mesh" for m in meshes.values())


def test_the_idealised_device_has_segments_and_no_discs():
    dev = ph.Device(ph.Design.paper())
    bodies = body_solids(dev, np.array([0, 0, 0.15, 0, 0, 0.0]))
    assert len(bodies) == 12 and all(kind == "line" for kind, _ in bodies.values())
    with pytest.raises(ValueError, match="unreachable"):
        body_solids(dev, np.array([0, 0, 1.0, 0, 0, 0]))


def test_the_workspace_keeps_the_core_handle_and_a_copy_without_it_agrees():
    """size_actuators and feel_summary run the core's forms on the handle; a workspace without
    it (unpickled: the handle does not pickle) is evaluated at its points, to the same
    result."""
    dev = ph.Device.paper(physical=ph.Physical.example())
    ws = ph.dexterous_workspace(dev, step=0.04)
    assert isinstance(ws.handle, _core.Workspace)
    again = pickle.loads(pickle.dumps(ws))
    assert again.handle is None
    np.testing.assert_array_equal(again.points, ws.points)
    for over in ("nominal", "all"):
        assert ph.size_actuators(dev, again, over=over) == ph.size_actuators(dev, ws, over=over)
        assert ph.feel_summary(dev, again, over) == ph.feel_summary(dev, ws, over)
