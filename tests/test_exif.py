from pathlib import Path

import numpy as np
import pytest

from wrivinder.exif import camera_exif, read_gps, read_photo_info, read_relative_altitude, save_jpeg

LUND = Path(__file__).resolve().parents[2] / "shared" / "data" / "lund" / "images"


def test_written_focal_reads_back_exactly(tmp_path):
    path = tmp_path / "a.jpg"
    save_jpeg(path, np.zeros((300, 400, 3), np.uint8), camera_exif(311.11, 400, 300, "acme", "cam"))
    info = read_photo_info(path)
    assert info.focal_px == pytest.approx(311.11, rel=1e-6)
    assert (info.make, info.model, info.width, info.height) == ("acme", "cam", 400, 300)
    assert info.focal_source == "exif_focal_plane"


def test_photo_without_exif_has_no_focal(tmp_path):
    from PIL import Image
    Image.fromarray(np.zeros((40, 50, 3), np.uint8)).save(tmp_path / "b.png")
    assert read_photo_info(tmp_path / "b.png").focal_px is None
    assert read_gps(tmp_path / "b.png") is None


@pytest.mark.skipif(not LUND.is_dir(), reason="shared Lund photos not present")
def test_lund_35mm_focal_and_gps():
    info = read_photo_info(LUND / "01.jpg")
    assert info.focal_source == "exif_35mm"
    assert info.focal_px == pytest.approx(35 / 36 * 1024)
    lat, lon, alt = read_gps(LUND / "01.jpg")
    assert lat == pytest.approx(55.69817, abs=1e-4) and lon == pytest.approx(13.19539, abs=1e-4)
    assert alt == pytest.approx(37.0)


def _with_xmp(path, xmp: bytes):
    """Insert an XMP APP1 segment after the JPEG's start-of-image marker, as DJI cameras do."""
    data = path.read_bytes()
    payload = b"http://ns.adobe.com/xap/1.0/\x00" + xmp
    path.write_bytes(data[:2] + b"\xff\xe1" + (len(payload) + 2).to_bytes(2, "big") + payload + data[2:])


@pytest.mark.parametrize("xmp", [b'<rdf:Description drone-dji:RelativeAltitude="+49.80" drone-dji:Gimbal="-55"/>',
                                 b"<drone-dji:RelativeAltitude>+49.80</drone-dji:RelativeAltitude>"])
def test_dji_relative_altitude_is_read_from_xmp(tmp_path, xmp):
    path = tmp_path / "dji.jpg"
    save_jpeg(path, np.zeros((24, 32, 3), np.uint8), camera_exif(30.0, 32, 24, "DJI", "FC3170"))
    assert read_relative_altitude(path) is None
    _with_xmp(path, xmp)
    assert read_relative_altitude(path) == pytest.approx(49.8)
    assert read_photo_info(path).width == 32  # still a readable JPEG
