"""Writing BVH exactly: FK of the written file (by ikviewer's reader, by an independent
slow reader, by bvhio) equals the FK of the source ASF/AMC; round trips through ASF/AMC."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import PAIRS
from test_bvh_reference import reference_bvh_fk

import ikviewer as ik
from ikviewer.core.bvh_write import ORDERS, euler_from_matrices
from ikviewer.core.formats import acclaim_motion, acclaim_skeleton

FRAMES = 40  # frames per take: enough to move every joint, short for CI


def _take(sk, mo, frames=FRAMES) -> ik.Motion:
    step = max(mo.n_frames // frames, 1)
    return ik.Motion(skeleton=sk, values=mo.values[::step][:frames], frame_rate=mo.frame_rate)


def _pair(request, data_file, assets_dir):
    asf, amc = request.param
    base = assets_dir if asf == "default.asf" else None
    if base is not None:
        return ik.load_files(base / asf, base / amc)
    return ik.load_files(data_file(asf), data_file(amc))


ALL_PAIRS = PAIRS + [("default.asf", "default_pose.amc"), ("default.asf", "wave.amc")]


@pytest.fixture(params=ALL_PAIRS, ids=[f"{a}+{m}" for a, m in ALL_PAIRS])
def source(request, data_file, assets_dir):
    """(skeleton, a bounded take) of every shared ASF/AMC pair and the bundled assets."""
    sk, mo = _pair(request, data_file, assets_dir)
    return sk, _take(sk, mo)


def _max_error(sk, mo, back_sk, back_mo) -> float:
    """Largest distance between the bone starts and ends of the two, over the bones of the
    source that the BVH kept (a left-out bone's start and end are its neighbours')."""
    a = ik.forward_kinematics(sk, mo.values)
    b = ik.forward_kinematics(back_sk, back_mo.values)
    err = 0.0
    for i, name in enumerate(sk.names):
        j = back_sk.bone_index(name) if name.lower() in back_sk._index else None
        if j is None:
            continue
        err = max(err, np.abs(a.starts[:, i] - b.starts[:, j]).max())
        err = max(err, np.abs(a.ends[:, i] - b.ends[:, j]).max())
    return err


def test_written_bvh_read_back_has_the_source_fk(source):
    sk, mo = source
    back_sk, back_mo = ik.parse_bvh(ik.format_bvh(sk, mo))
    assert _max_error(sk, mo, back_sk, back_mo) < 1e-9 * sk.height()


def test_every_source_point_is_a_joint_or_end_site_of_the_written_bvh(source):
    sk, mo = source
    where, sites, _ = reference_bvh_fk(ik.format_bvh(sk, mo))
    fk = ik.forward_kinematics(sk, mo.values)
    tol = 1e-9 * sk.height()
    points = list(where.values()) + list(sites.values())
    for i, name in enumerate(sk.names):
        if name in where:  # a joint sits at its bone's start
            assert np.abs(where[name] - fk.starts[:, i]).max() < tol, name
        if name in sites:  # a leaf's End Site at its end
            assert np.abs(sites[name] - fk.ends[:, i]).max() < tol, name
        for p in (fk.starts[:, i], fk.ends[:, i]):  # left-out bones: a neighbour's joint
            assert min(np.abs(q - p).max() for q in points) < tol, name


def test_bvhio_reads_the_written_bvh_at_the_source_positions(source, tmp_path):
    bvhio = pytest.importorskip("bvhio")
    sk, mo = source
    mo = _take(sk, mo, 5)
    ik.save_bvh(sk, mo, tmp_path / "t.bvh")
    root = bvhio.readAsHierarchy(str(tmp_path / "t.bvh"))
    fk = ik.forward_kinematics(sk, mo.values)
    for f in range(mo.n_frames):
        root.loadPose(f)
        for joint, _, _ in root.layout():
            got = np.array(joint.PositionWorld, dtype=float)
            want = fk.starts[f, sk.bone_index(joint.Name)]
            # bvhio computes in float32 (glm): agree to its precision
            assert np.abs(got - want).max() < 2e-5 * sk.height(), joint.Name


@pytest.mark.parametrize("decimals", [6, 4])
def test_rounded_bvh_stays_within_its_bound(source, decimals):
    sk, mo = source
    back_sk, back_mo = ik.parse_bvh(ik.format_bvh(sk, mo, decimals=decimals))
    assert _max_error(sk, mo, back_sk, back_mo) < 10.0**-decimals * sk.height()


def test_bvh_through_asf_amc_back_to_bvh_keeps_the_positions(source, tmp_path):
    sk, mo = source
    ik.save_bvh(sk, mo, tmp_path / "a.bvh")
    bsk, bmo = ik.load_bvh(tmp_path / "a.bvh")
    ask = acclaim_skeleton(bsk)
    ik.save_skeleton(ask, tmp_path / "b.asf")
    ik.save_motion(acclaim_motion(bmo, ask), tmp_path / "b.amc")
    csk, cmo = ik.load_files(tmp_path / "b.asf", tmp_path / "b.amc")
    ik.save_bvh(csk, cmo, tmp_path / "c.bvh")
    a_where, a_sites, _ = reference_bvh_fk((tmp_path / "a.bvh").read_text())
    c_where, c_sites, _ = reference_bvh_fk((tmp_path / "c.bvh").read_text())
    a_pts = list(a_where.values()) + list(a_sites.values())
    c_pts = list(c_where.values()) + list(c_sites.values())
    assert len(a_pts) == len(c_pts)
    # the ASF/AMC files hold 10 significant digits
    assert max(np.abs(p - q).max() for p, q in zip(a_pts, c_pts, strict=True)) < (
        1e-7 * sk.height()
    )


def test_bvh_read_and_written_again_keeps_the_positions(source):
    sk, mo = source
    text = ik.format_bvh(sk, mo)
    again = ik.format_bvh(*ik.parse_bvh(text))

    def words(t: str) -> list[str]:  # the hierarchy without its numbers
        return [w for w in t.split("MOTION")[0].split() if not w[-1].isdigit()]

    assert words(again) == words(text)
    a, _, _ = reference_bvh_fk(text)
    b, _, _ = reference_bvh_fk(again)
    for name in a:
        assert np.abs(a[name] - b[name]).max() < 1e-9 * sk.height(), name


@pytest.mark.parametrize("order", ORDERS)
def test_every_rotation_order_writes_the_same_motion(data_file, order):
    sk, mo = ik.load_files(data_file("01.asf"), data_file("01_01.amc"))
    mo = _take(sk, mo, 10)
    text = ik.format_bvh(sk, mo, order=order)
    assert f"CHANNELS 3 {order[0]}rotation {order[1]}rotation {order[2]}rotation" in text
    assert _max_error(sk, mo, *ik.parse_bvh(text)) < 1e-9 * sk.height()


@pytest.mark.parametrize("order", ORDERS)
def test_euler_angles_rebuild_the_matrix_even_at_gimbal_lock(order):
    from ikviewer.core.rotations import euler_matrix

    rng = np.random.default_rng(5)
    angles = rng.uniform(-np.pi, np.pi, (200, 3))
    angles[:50, 1] = np.pi / 2  # the middle angle at lock, and next to it
    angles[50:100, 1] = -np.pi / 2 + rng.uniform(-1e-9, 1e-9, 50)
    # intrinsic A B C = the fixed-axis sequence C B A
    mats = np.stack([euler_matrix(order[::-1].lower(), a[::-1]) for a in angles])
    got = euler_from_matrices(mats, order)
    back = np.stack([euler_matrix(order[::-1].lower(), a[::-1]) for a in got])
    assert np.abs(back - mats).max() < 1e-14


def test_written_angles_do_not_jump_by_whole_turns(data_file):
    sk, mo = ik.load_files(data_file("01.asf"), data_file("01_01.amc"))
    text = ik.format_bvh(sk, mo)
    rows = np.array([r.split() for r in text.split("Frame Time:")[1].splitlines()[1:]], float)
    rotations = rows[:, 3:]  # after the root's 3 position channels
    assert np.abs(np.diff(rotations, axis=0)).max() < 180


def test_failed_bvh_save_keeps_the_old_file(tmp_path, monkeypatch, default_asf):
    import os

    sk = ik.load_skeleton(default_asf)
    target = tmp_path / "keep.bvh"
    target.write_text("old contents\n")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(ik.IkViewerError, match="No space left"):
        ik.save_bvh(sk, None, target)
    assert target.read_text() == "old contents\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.bvh"]


def test_every_bone_is_a_joint_unless_the_compact_form_is_asked(data_file):
    sk = ik.load_skeleton(data_file("01.asf"))
    lean = ik.format_bvh(sk, keep_empty_joints=False)
    full = ik.format_bvh(sk)
    assert "JOINT lhipjoint" not in lean and "JOINT lfemur" in lean
    assert "JOINT lhipjoint" in full and "CHANNELS 0" in full
    assert lean.count("JOINT") == sk.n_bones - 3 and full.count("JOINT") == sk.n_bones - 1
    leaves = sum(1 for c in sk.children if not c)
    assert lean.count("End Site") == leaves


ODD_BONES = """begin
name a
direction 0 1 0
length 2
axis 10 -20 30 ZYX
dof rz rx
end
begin
name b
direction 1 1 0
length 1.5
axis -40 15 5 XZY
dof tx ty tz rx
end
begin
name c
direction 0 0 1
length 1
axis 0 90 0 XYZ
dof ry rx rz
end
begin
name d
direction 1 0 0
length 0.5
axis 0 0 0 XYZ
end"""


def test_odd_asf_frames_orders_presets_and_translations_are_written_exactly():
    from helpers import asf_text

    root = "order RZ TX RX TY RY TZ\naxis ZYX\nposition 1 2 3\norientation 10 20 30"
    sk = ik.parse_asf(asf_text(ODD_BONES, "root a d\na b\nb c", root=root))
    rng = np.random.default_rng(3)
    values = rng.uniform(-2, 2, (25, sk.n_dofs))
    mo = ik.Motion(skeleton=sk, values=values)
    text = ik.format_bvh(sk, mo, order="YXZ")
    where, sites, _ = reference_bvh_fk(text)
    fk = ik.forward_kinematics(sk, values)
    for name in ("a", "b", "c", "d"):
        i = sk.bone_index(name)
        assert np.abs(where[name] - fk.starts[:, i]).max() < 1e-12, name
    for name in ("c", "d"):  # the leaves' End Sites at their ends
        assert np.abs(sites[name] - fk.ends[:, sk.bone_index(name)]).max() < 1e-12, name
    back_sk, back_mo = ik.parse_bvh(text)
    back = ik.forward_kinematics(back_sk, back_mo.values)
    for name in ("a", "b", "c", "d"):
        i, j = sk.bone_index(name), back_sk.bone_index(name)
        assert np.abs(back.starts[:, j] - fk.starts[:, i]).max() < 1e-12, name
