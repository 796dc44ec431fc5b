"""PCD reading and writing: round trips, Open3D's files, PCL's conventions, bad files."""

import struct

import numpy as np
import open3d as o3d
import pytest

from perception.errors import InputError
from perception.pcd import lzf_decompress, read_pcd, write_pcd


@pytest.fixture
def cloud():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(500, 3))
    points[7] = np.nan  # organised clouds carry NaN points
    return points, rng.integers(0, 6, size=500), rng.integers(0, 256, size=(500, 3))


@pytest.mark.parametrize("binary", [True, False])
def test_round_trip(tmp_path, cloud, binary):
    points, labels, rgb = cloud
    path = tmp_path / "cloud.pcd"
    write_pcd(path, points, labels=labels, rgb=rgb, binary=binary,
              viewpoint=(0.1, 0.0, 1.5, 1.0, 0.0, 0.0, 0.0), comments=("labels: 1=table",))
    read = read_pcd(path)
    np.testing.assert_array_equal(read.points_m, points.astype(np.float32).astype(float))
    np.testing.assert_array_equal(read.labels, labels)
    np.testing.assert_array_equal(read.rgb, rgb)
    assert (read.width, read.height) == (500, 1)
    assert read.viewpoint == pytest.approx((0.1, 0.0, 1.5, 1.0, 0.0, 0.0, 0.0))
    assert set(read.fields) == {"x", "y", "z", "rgb", "label"}
    finite = read.finite()
    assert len(finite.points_m) == 499 and np.all(np.isfinite(finite.points_m))


def test_points_only_round_trip(tmp_path):
    points = np.array([[0.0, 1.0, 2.0], [3.5, -4.25, 1e-3]])
    write_pcd(tmp_path / "xyz.pcd", points, binary=False)
    read = read_pcd(tmp_path / "xyz.pcd")
    np.testing.assert_allclose(read.points_m, points, rtol=1e-7)
    assert read.labels is None and read.rgb is None


@pytest.mark.parametrize("options", [{"write_ascii": True}, {"compressed": True}, {}])
def test_reads_open3d_files(tmp_path, options):
    rng = np.random.default_rng(1)
    points, colours = rng.normal(size=(300, 3)), rng.integers(0, 256, size=(300, 3))
    written = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    written.colors = o3d.utility.Vector3dVector(colours / 255.0)
    o3d.io.write_point_cloud(str(tmp_path / "o3d.pcd"), written, **options)
    read = read_pcd(tmp_path / "o3d.pcd")
    np.testing.assert_allclose(read.points_m, points, atol=1e-6)
    np.testing.assert_array_equal(read.rgb, colours)


def test_open3d_reads_ours(tmp_path, cloud):
    points, labels, rgb = cloud
    for binary in (True, False):
        write_pcd(tmp_path / "ours.pcd", points[8:], labels=labels[8:], rgb=rgb[8:], binary=binary)
        read = o3d.io.read_point_cloud(str(tmp_path / "ours.pcd"))
        np.testing.assert_allclose(np.asarray(read.points), points[8:], atol=1e-6)
        np.testing.assert_allclose(np.asarray(read.colors) * 255.0, rgb[8:], atol=1e-3)


def test_pcl_ascii_packed_float_colour_and_padding(tmp_path):
    """PCL writes a float `rgb` field as the unsigned integer of its bits, may pad records
    with `_` fields and has fields with COUNT > 1."""
    packed = (10 << 16) | (20 << 8) | 30
    text = ("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z rgb _ normal\nSIZE 4 4 4 4 1 4\n"
            "TYPE F F F F U F\nCOUNT 1 1 1 1 1 3\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n"
            f"1 2 3 {packed} 0 0 0 1\nnan nan nan 0 0 0 0 0\n")
    (tmp_path / "pcl.pcd").write_text(text)
    read = read_pcd(tmp_path / "pcl.pcd")
    assert read.rgb[0].tolist() == [10, 20, 30]
    assert read.fields["normal"].shape == (2, 3)
    assert np.isnan(read.points_m[1]).all()


def test_lzf_back_references():
    # literal "abc", then a back-reference of length 6 at distance 3 (overlapping copy)
    data = bytes([2]) + b"abc" + bytes([(4 << 5) | 0, 2])
    assert lzf_decompress(data, 9) == b"abcabcabc"
    with pytest.raises(InputError, match="LZF"):
        lzf_decompress(bytes([5]) + b"ab", 6)


def test_binary_compressed_written_by_hand(tmp_path):
    header = ("VERSION 0.7\nFIELDS x y z label\nSIZE 4 4 4 4\nTYPE F F F U\nCOUNT 1 1 1 1\n"
              "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary_compressed\n")
    raw = struct.pack("<2f2f2f2I", 1, 2, 3, 4, 5, 6, 7, 8)  # field after field
    literal = b"".join(bytes([len(raw[i:i + 32]) - 1]) + raw[i:i + 32]
                       for i in range(0, len(raw), 32))
    (tmp_path / "c.pcd").write_bytes(header.encode() + struct.pack("<II", len(literal), len(raw))
                                     + literal)
    read = read_pcd(tmp_path / "c.pcd")
    assert read.points_m.tolist() == [[1, 3, 5], [2, 4, 6]]
    assert read.labels.tolist() == [7, 8]


@pytest.mark.parametrize("text, message", [
    ("VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n", "'z'"),
    ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nPOINTS 2\nDATA ascii\n1 2 3\n",
     "rows"),
    ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA zip\n", "DATA"),
    ("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9\nPOINTS 9\nDATA binary\nab",
     "bytes"),
    ("hello\n", "DATA"),
])
def test_malformed_files_raise_input_error(tmp_path, text, message):
    (tmp_path / "bad.pcd").write_bytes(text.encode())
    with pytest.raises(InputError, match=message):
        read_pcd(tmp_path / "bad.pcd")


def test_missing_file_and_bad_arguments(tmp_path):
    with pytest.raises(InputError, match="cannot read"):
        read_pcd(tmp_path / "missing.pcd")
    with pytest.raises(InputError, match="labels"):
        write_pcd(tmp_path / "x.pcd", np.zeros((2, 3)), labels=np.array([-1, 0]))
    with pytest.raises(InputError, match="shape"):
        write_pcd(tmp_path / "x.pcd", np.zeros((2, 2)))
