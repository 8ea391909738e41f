"""Zstd chunk compression of a recorded MCAP file, records kept byte for byte.

rosbags writes MCAP chunks uncompressed. `ros2 bag record -s mcap
--storage-preset-profile zstd_fast` compresses inside the MCAP file instead, which
every MCAP reader (rosbags, `ros2 bag`, Foxglove) decompresses transparently, so
metadata.yaml and the file name stay as they are (rosbag2's own `compression_mode`
would rename the file and force whole-file decompression on replay). We use the
`mcap` library's writer rather than re-implementing chunk compression.
"""
from __future__ import annotations

import os
from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer

from nerf_nav.bag.writer import BagError


def zstd_compress_mcap(path: Path | str, chunk_size: int = 4 * 1024 * 1024) -> tuple[int, int]:
    """Rewrite MCAP file `path` in place with zstd-compressed chunks; returns (bytes before, after).

    Schemas, channels, messages (log time, publish time, sequence, data) and metadata
    records are copied unchanged. The new file replaces the old one only once complete.
    """
    path = Path(path)
    if not path.is_file():
        raise BagError(f"no MCAP file at {path}")
    tmp = path.with_name(path.name + ".zstd.tmp")
    before = path.stat().st_size
    try:
        with path.open("rb") as src, tmp.open("wb") as dst:
            reader = make_reader(src)
            header = reader.get_header()
            summary = reader.get_summary()
            if summary is None:
                raise BagError(f"MCAP file {path} has no summary (unfinished recording?)")
            writer = Writer(dst, chunk_size=chunk_size, compression=CompressionType.ZSTD)
            writer.start(profile=header.profile, library=header.library)
            schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data)
                          for sid, s in sorted(summary.schemas.items())}
            channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                        schema_ids.get(c.schema_id, 0), c.metadata)
                           for cid, c in sorted(summary.channels.items())}
            for _schema, channel, message in reader.iter_messages(log_time_order=True):
                writer.add_message(channel_ids[channel.id], message.log_time, message.data,
                                   message.publish_time, message.sequence)
            for record in reader.iter_metadata():
                writer.add_metadata(record.name, dict(record.metadata))
            writer.finish()
        os.replace(tmp, path)
    except BagError:
        raise
    except Exception as exc:
        raise BagError(f"cannot compress MCAP file {path}: {type(exc).__name__}: {exc}") from None
    finally:
        tmp.unlink(missing_ok=True)
    return before, path.stat().st_size
