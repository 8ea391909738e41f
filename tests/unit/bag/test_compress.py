"""Zstd chunk compression keeps every record and shrinks a compressible bag."""
import pytest
from mcap.reader import make_reader

from nerf_nav.bag.compress import zstd_compress_mcap
from nerf_nav.bag.reader import iter_raw, summarize
from nerf_nav.bag.writer import BagError, BagWriter
from nerf_nav.contract import TOPICS


def _bag(path, n=40):
    writer = BagWriter(path, TOPICS)
    for k in range(n):  # compressible payloads, distinct per message
        writer.write("/clock", 1_000_000_000 + k, bytes([k % 7]) * 20_000 + k.to_bytes(4, "little"))
    writer.close()
    return next(path.glob("*.mcap"))


def test_compression_keeps_records_and_shrinks(tmp_path):
    mcap_file = _bag(tmp_path / "bag")
    before_msgs = list(iter_raw(tmp_path / "bag"))
    before_topics = [(t.name, t.msg_type, t.count) for t in summarize(tmp_path / "bag").topics]
    before, after = zstd_compress_mcap(mcap_file)
    assert after < before / 5
    assert list(iter_raw(tmp_path / "bag")) == before_msgs
    assert [(t.name, t.msg_type, t.count) for t in summarize(tmp_path / "bag").topics] == before_topics
    with open(mcap_file, "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        chunks = reader.get_summary().chunk_indexes
        assert chunks and all(c.compression == "zstd" for c in chunks)
    assert not list(tmp_path.glob("bag/*.tmp"))


def test_compression_errors_name_the_file_and_keep_it(tmp_path):
    with pytest.raises(BagError, match="no MCAP file"):
        zstd_compress_mcap(tmp_path / "missing.mcap")
    broken = tmp_path / "broken.mcap"
    broken.write_bytes(b"not an mcap file")
    with pytest.raises(BagError, match="cannot compress"):
        zstd_compress_mcap(broken)
    assert broken.read_bytes() == b"not an mcap file"
