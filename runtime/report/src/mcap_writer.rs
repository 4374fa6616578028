//! A streaming writer of MCAP files (mcap.dev/spec, version 0): the records this project
//! writes, little-endian, with the CRC-32 checks the format has.
//!
//! The file is laid out as
//! `magic Header Schema* Channel* (Chunk MessageIndex*)* DataEnd Summary SummaryOffset* Footer
//! magic`. Schemas and channels are declared before the first message, outside the chunks, and
//! repeated in the summary with the statistics and one chunk index per chunk, so readers can
//! seek. Chunks are not compressed.
//!
//! Each chunk, with its message indexes, reaches the underlying writer (and is flushed) when it
//! fills, and the open one when the writer is dropped: a file whose writing stopped early (a
//! run stopped, a full disk, the process killed) holds every closed chunk and reads as a
//! summary-less MCAP file.

use std::collections::BTreeMap;
use std::io::{self, Write};

/// The file's first and last 8 bytes: `0x89 MCAP 0 \r \n`.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// Uncompressed bytes of messages past which a chunk is closed and written: large enough that
/// the chunk and message-index overhead stays small, small enough that a cut file loses little.
pub const CHUNK_BYTES: usize = 1 << 20;

/// Record opcodes (mcap.dev/spec, "Records").
mod op {
    pub const HEADER: u8 = 0x01;
    pub const FOOTER: u8 = 0x02;
    pub const SCHEMA: u8 = 0x03;
    pub const CHANNEL: u8 = 0x04;
    pub const MESSAGE: u8 = 0x05;
    pub const CHUNK: u8 = 0x06;
    pub const MESSAGE_INDEX: u8 = 0x07;
    pub const CHUNK_INDEX: u8 = 0x08;
    pub const STATISTICS: u8 = 0x0B;
    pub const SUMMARY_OFFSET: u8 = 0x0E;
    pub const DATA_END: u8 = 0x0F;
}

/// The CRC-32 of `bytes`: the IEEE 802.3 polynomial, as zlib's `crc32`, the CRC the MCAP
/// format uses.
fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// Appends `s` as an MCAP string: its length in bytes (u32), then its UTF-8.
fn put_str(buf: &mut Vec<u8>, s: &str) {
    put_bytes(buf, s.as_bytes());
}

/// Appends `bytes` with their length as a u32 prefix.
fn put_bytes(buf: &mut Vec<u8>, bytes: &[u8]) {
    let len = u32::try_from(bytes.len()).expect("an MCAP string or byte field is under 4 GiB");
    buf.extend_from_slice(&len.to_le_bytes());
    buf.extend_from_slice(bytes);
}

/// Appends a record: its opcode, its content's length (u64), then the content `fill` writes.
fn put_record(buf: &mut Vec<u8>, opcode: u8, fill: impl FnOnce(&mut Vec<u8>)) {
    buf.push(opcode);
    let at = buf.len();
    buf.extend_from_slice(&0u64.to_le_bytes());
    fill(buf);
    let len = (buf.len() - at - 8) as u64;
    buf[at..at + 8].copy_from_slice(&len.to_le_bytes());
}

/// Appends a map or array field: its content's length in bytes (u32), then the content.
fn put_prefixed(buf: &mut Vec<u8>, fill: impl FnOnce(&mut Vec<u8>)) {
    let at = buf.len();
    buf.extend_from_slice(&0u32.to_le_bytes());
    fill(buf);
    let len = u32::try_from(buf.len() - at - 4).expect("an MCAP map is under 4 GiB");
    buf[at..at + 4].copy_from_slice(&len.to_le_bytes());
}

/// The chunk being filled.
#[derive(Default)]
struct Chunk {
    /// Its records (uncompressed), as they will appear in the chunk.
    records: Vec<u8>,
    /// Earliest and latest `log_time` of its messages (ns).
    start: u64,
    end: u64,
    /// Per channel, `(log_time, offset in records)` of each of its messages.
    index: BTreeMap<u16, Vec<(u64, u64)>>,
}

/// A streaming MCAP writer to `out` (a file, typically behind a `BufWriter`).
pub struct McapWriter<W: Write> {
    out: W,
    /// Bytes written to `out` so far: the offset of the next record.
    position: u64,
    /// The CRC of the data section so far (from the leading magic).
    data_crc: crc32fast::Hasher,
    /// Schema and channel records as written, repeated in the summary.
    schema_records: Vec<u8>,
    channel_records: Vec<u8>,
    schema_count: u16,
    /// Messages of each declared channel.
    channel_counts: BTreeMap<u16, u64>,
    chunk: Chunk,
    /// The chunk index records, for the summary.
    chunk_indexes: Vec<u8>,
    chunk_count: u32,
    message_count: u64,
    /// Earliest and latest `log_time` of the file's messages (ns).
    start: u64,
    end: u64,
    finished: bool,
}

impl<W: Write> McapWriter<W> {
    /// Starts a file on `out`: the magic and the Header record (`profile`, this library's name).
    pub fn new(out: W, profile: &str) -> io::Result<Self> {
        let mut writer = McapWriter {
            out,
            position: 0,
            data_crc: crc32fast::Hasher::new(),
            schema_records: Vec::new(),
            channel_records: Vec::new(),
            schema_count: 0,
            channel_counts: BTreeMap::new(),
            chunk: Chunk::default(),
            chunk_indexes: Vec::new(),
            chunk_count: 0,
            message_count: 0,
            start: u64::MAX,
            end: 0,
            finished: false,
        };
        let mut buf = MAGIC.to_vec();
        put_record(&mut buf, op::HEADER, |b| {
            put_str(b, profile);
            put_str(b, concat!("sot-report ", env!("CARGO_PKG_VERSION")));
        });
        writer.emit(&buf)?;
        Ok(writer)
    }

    /// Writes `bytes` to the data section.
    fn emit(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.out.write_all(bytes)?;
        self.data_crc.update(bytes);
        self.position += bytes.len() as u64;
        Ok(())
    }

    /// Declares a schema (`encoding` e.g. `jsonschema`); returns its id (1, 2, …).
    pub fn add_schema(&mut self, name: &str, encoding: &str, data: &[u8]) -> io::Result<u16> {
        self.schema_count += 1;
        let id = self.schema_count;
        let mut buf = Vec::new();
        put_record(&mut buf, op::SCHEMA, |b| {
            b.extend_from_slice(&id.to_le_bytes());
            put_str(b, name);
            put_str(b, encoding);
            put_bytes(b, data);
        });
        self.emit(&buf)?;
        self.schema_records.extend_from_slice(&buf);
        Ok(id)
    }

    /// Declares a channel of schema `schema` on `topic` (`message_encoding` e.g. `json`), with
    /// no metadata; returns its id (0, 1, …).
    pub fn add_channel(
        &mut self,
        schema: u16,
        topic: &str,
        message_encoding: &str,
    ) -> io::Result<u16> {
        let id = u16::try_from(self.channel_counts.len()).expect("fewer than 65536 channels");
        let mut buf = Vec::new();
        put_record(&mut buf, op::CHANNEL, |b| {
            b.extend_from_slice(&id.to_le_bytes());
            b.extend_from_slice(&schema.to_le_bytes());
            put_str(b, topic);
            put_str(b, message_encoding);
            put_prefixed(b, |_| {});
        });
        self.emit(&buf)?;
        self.channel_records.extend_from_slice(&buf);
        self.channel_counts.insert(id, 0);
        Ok(id)
    }

    /// Adds a message of `channel` at `log_time = publish_time = time` (ns); its sequence number
    /// is the channel's count of messages so far. Writes the chunk when it is full.
    pub fn write_message(&mut self, channel: u16, time: u64, data: &[u8]) -> io::Result<()> {
        let count = self
            .channel_counts
            .get_mut(&channel)
            .expect("messages go to a declared channel");
        let sequence = *count as u32;
        *count += 1;
        let chunk = &mut self.chunk;
        if chunk.records.is_empty() {
            chunk.start = time;
            chunk.end = time;
        }
        chunk.start = chunk.start.min(time);
        chunk.end = chunk.end.max(time);
        let offset = chunk.records.len() as u64;
        chunk.index.entry(channel).or_default().push((time, offset));
        put_record(&mut chunk.records, op::MESSAGE, |b| {
            b.extend_from_slice(&channel.to_le_bytes());
            b.extend_from_slice(&sequence.to_le_bytes());
            b.extend_from_slice(&time.to_le_bytes());
            b.extend_from_slice(&time.to_le_bytes());
            b.extend_from_slice(data);
        });
        self.message_count += 1;
        self.start = self.start.min(time);
        self.end = self.end.max(time);
        if self.chunk.records.len() >= CHUNK_BYTES {
            self.close_chunk()?;
        }
        Ok(())
    }

    /// Writes the open chunk, if it holds a message, with its message indexes, records its
    /// chunk index, and flushes `out`.
    fn close_chunk(&mut self) -> io::Result<()> {
        if self.chunk.records.is_empty() {
            return Ok(());
        }
        let chunk = std::mem::take(&mut self.chunk);
        let size = chunk.records.len() as u64;
        let chunk_start = self.position;
        let mut buf = Vec::with_capacity(chunk.records.len() + 64);
        put_record(&mut buf, op::CHUNK, |b| {
            b.extend_from_slice(&chunk.start.to_le_bytes());
            b.extend_from_slice(&chunk.end.to_le_bytes());
            b.extend_from_slice(&size.to_le_bytes());
            b.extend_from_slice(&crc32(&chunk.records).to_le_bytes());
            put_str(b, "");
            b.extend_from_slice(&size.to_le_bytes());
            b.extend_from_slice(&chunk.records);
        });
        let chunk_length = buf.len() as u64;
        let mut index_offsets = Vec::new();
        for (&channel, entries) in &chunk.index {
            index_offsets.push((channel, chunk_start + buf.len() as u64));
            put_record(&mut buf, op::MESSAGE_INDEX, |b| {
                b.extend_from_slice(&channel.to_le_bytes());
                put_prefixed(b, |b| {
                    for &(time, offset) in entries {
                        b.extend_from_slice(&time.to_le_bytes());
                        b.extend_from_slice(&offset.to_le_bytes());
                    }
                });
            });
        }
        let index_length = buf.len() as u64 - chunk_length;
        self.emit(&buf)?;
        self.out.flush()?;
        put_record(&mut self.chunk_indexes, op::CHUNK_INDEX, |b| {
            b.extend_from_slice(&chunk.start.to_le_bytes());
            b.extend_from_slice(&chunk.end.to_le_bytes());
            b.extend_from_slice(&chunk_start.to_le_bytes());
            b.extend_from_slice(&chunk_length.to_le_bytes());
            put_prefixed(b, |b| {
                for &(channel, offset) in &index_offsets {
                    b.extend_from_slice(&channel.to_le_bytes());
                    b.extend_from_slice(&offset.to_le_bytes());
                }
            });
            b.extend_from_slice(&index_length.to_le_bytes());
            put_str(b, "");
            b.extend_from_slice(&size.to_le_bytes());
            b.extend_from_slice(&size.to_le_bytes());
        });
        self.chunk_count += 1;
        Ok(())
    }

    /// Ends the file: the last chunk, DataEnd with the data section's CRC, the summary
    /// (schemas, channels, statistics, chunk indexes), the summary offsets, the Footer with the
    /// summary's CRC, and the magic; then flushes.
    pub fn finish(mut self) -> io::Result<()> {
        self.close_chunk()?;
        let mut data_end = Vec::new();
        put_record(&mut data_end, op::DATA_END, |b| {
            b.extend_from_slice(&self.data_crc.clone().finalize().to_le_bytes());
        });
        self.emit(&data_end)?;

        let summary_start = self.position;
        let mut summary = Vec::new();
        let mut groups = Vec::new();
        let mut group = |summary: &mut Vec<u8>, opcode: u8, records: &[u8]| {
            if !records.is_empty() {
                groups.push((opcode, summary_start + summary.len() as u64, records.len()));
                summary.extend_from_slice(records);
            }
        };
        group(&mut summary, op::SCHEMA, &self.schema_records);
        group(&mut summary, op::CHANNEL, &self.channel_records);
        let mut statistics = Vec::new();
        put_record(&mut statistics, op::STATISTICS, |b| {
            b.extend_from_slice(&self.message_count.to_le_bytes());
            b.extend_from_slice(&self.schema_count.to_le_bytes());
            b.extend_from_slice(&(self.channel_counts.len() as u32).to_le_bytes());
            b.extend_from_slice(&0u32.to_le_bytes()); // attachments
            b.extend_from_slice(&0u32.to_le_bytes()); // metadata
            b.extend_from_slice(&self.chunk_count.to_le_bytes());
            let (start, end) = if self.message_count > 0 {
                (self.start, self.end)
            } else {
                (0, 0)
            };
            b.extend_from_slice(&start.to_le_bytes());
            b.extend_from_slice(&end.to_le_bytes());
            put_prefixed(b, |b| {
                for (&channel, &count) in &self.channel_counts {
                    b.extend_from_slice(&channel.to_le_bytes());
                    b.extend_from_slice(&count.to_le_bytes());
                }
            });
        });
        group(&mut summary, op::STATISTICS, &statistics);
        group(&mut summary, op::CHUNK_INDEX, &self.chunk_indexes);
        let summary_offset_start = summary_start + summary.len() as u64;
        for (opcode, start, length) in groups {
            put_record(&mut summary, op::SUMMARY_OFFSET, |b| {
                b.push(opcode);
                b.extend_from_slice(&start.to_le_bytes());
                b.extend_from_slice(&(length as u64).to_le_bytes());
            });
        }
        // The footer's CRC covers the summary and the footer up to the CRC itself.
        summary.push(op::FOOTER);
        summary.extend_from_slice(&20u64.to_le_bytes());
        summary.extend_from_slice(&summary_start.to_le_bytes());
        summary.extend_from_slice(&summary_offset_start.to_le_bytes());
        let crc = crc32(&summary);
        summary.extend_from_slice(&crc.to_le_bytes());
        summary.extend_from_slice(MAGIC);
        self.out.write_all(&summary)?;
        self.position += summary.len() as u64;
        self.out.flush()?;
        self.finished = true;
        Ok(())
    }
}

impl<W: Write> Drop for McapWriter<W> {
    /// A writer dropped before [`McapWriter::finish`] (an error or a stop on the way) writes its
    /// open chunk, so the file keeps every message given to it, without a summary.
    fn drop(&mut self) {
        if !self.finished {
            let _ = self.close_chunk().and_then(|()| self.out.flush());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The records of `bytes` from `at`: `(offset, opcode, content)`, up to the first record
    /// that does not fit.
    fn records(bytes: &[u8], mut at: usize) -> Vec<(usize, u8, &[u8])> {
        let mut out = Vec::new();
        while at + 9 <= bytes.len() {
            let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
            let Some(content) = bytes.get(at + 9..at + 9 + len) else {
                break;
            };
            out.push((at, bytes[at], content));
            at += 9 + len;
        }
        out
    }

    fn u64_at(bytes: &[u8], at: usize) -> u64 {
        u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
    }

    #[test]
    fn the_crc_is_the_ieee_crc32() {
        // The check value of CRC-32/ISO-HDLC (zlib's crc32) for the nine ASCII digits.
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(crc32(b""), 0);
    }

    #[test]
    fn a_finished_file_has_its_sections_and_checksums_in_place() {
        let mut bytes = Vec::new();
        let mut writer = McapWriter::new(&mut bytes, "").unwrap();
        let schema = writer.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = writer.add_channel(schema, "/a", "json").unwrap();
        let b = writer.add_channel(schema, "/b", "json").unwrap();
        writer.write_message(a, 5, b"{\"x\":1}").unwrap();
        writer.write_message(b, 5, b"{}").unwrap();
        writer.write_message(a, 10, b"{\"x\":2}").unwrap();
        writer.finish().unwrap();

        assert_eq!(&bytes[..8], MAGIC);
        assert_eq!(&bytes[bytes.len() - 8..], MAGIC);
        let opcodes: Vec<u8> = records(&bytes, 8).iter().map(|r| r.1).collect();
        // Header, schema, 2 channels, chunk, 2 message indexes, data end; the summary: schema,
        // 2 channels, statistics, chunk index, 4 summary offsets; the footer.
        assert_eq!(
            opcodes,
            [1, 3, 4, 4, 6, 7, 7, 15, 3, 4, 4, 11, 8, 14, 14, 14, 14, 2]
        );
        let all = records(&bytes, 8);
        let (data_end, _, content) = all[7];
        let crc = u32::from_le_bytes(content.try_into().unwrap());
        assert_eq!(crc, crc32(&bytes[..data_end]), "the data section's CRC");
        let footer = bytes.len() - 8 - 29;
        assert_eq!(all[17].0, footer);
        let summary_start = u64_at(&bytes, footer + 9) as usize;
        assert_eq!(
            summary_start, all[8].0,
            "the summary starts at its first schema"
        );
        let offsets_start = u64_at(&bytes, footer + 17) as usize;
        assert_eq!(offsets_start, all[13].0);
        let summary_crc = u32::from_le_bytes(bytes[footer + 25..footer + 29].try_into().unwrap());
        assert_eq!(summary_crc, crc32(&bytes[summary_start..footer + 25]));
        // The chunk index points at the chunk and its first message index.
        let (chunk_at, _, chunk) = all[4];
        let index = all[12].2;
        assert_eq!(u64_at(index, 0), 5, "earliest message");
        assert_eq!(u64_at(index, 8), 10, "latest message");
        assert_eq!(u64_at(index, 16) as usize, chunk_at);
        assert_eq!(u64_at(index, 24) as usize, chunk.len() + 9);
        // The chunk's records: three messages, the CRC over them.
        let size = u64_at(chunk, 16) as usize;
        let inner = &chunk[chunk.len() - size..];
        assert_eq!(
            u32::from_le_bytes(chunk[24..28].try_into().unwrap()),
            crc32(inner)
        );
        assert_eq!(records(inner, 0).len(), 3);
        // The statistics count the messages of each channel.
        let statistics = all[11].2;
        assert_eq!(u64_at(statistics, 0), 3);
    }

    #[test]
    fn a_writer_dropped_unfinished_leaves_its_messages_without_a_summary() {
        let mut bytes = Vec::new();
        {
            let mut writer = McapWriter::new(&mut bytes, "").unwrap();
            let schema = writer.add_schema("s", "jsonschema", b"{}").unwrap();
            let a = writer.add_channel(schema, "/a", "json").unwrap();
            for t in 0..3 {
                writer.write_message(a, t, b"{}").unwrap();
            }
        }
        let opcodes: Vec<u8> = records(&bytes, 8).iter().map(|r| r.1).collect();
        assert_eq!(
            opcodes,
            [1, 3, 4, 6, 7],
            "header, schema, channel, chunk, its index"
        );
        assert_ne!(&bytes[bytes.len() - 8..], MAGIC, "no footer");
    }

    #[test]
    fn a_full_chunk_is_written_before_the_file_ends() {
        let mut bytes = Vec::new();
        let mut writer = McapWriter::new(&mut bytes, "").unwrap();
        let schema = writer.add_schema("s", "jsonschema", b"{}").unwrap();
        let a = writer.add_channel(schema, "/a", "json").unwrap();
        let message = vec![b' '; 1000];
        for t in 0..(CHUNK_BYTES / 1000 + 10) as u64 {
            writer.write_message(a, t, &message).unwrap();
        }
        assert_eq!(
            writer.chunk_count, 1,
            "one chunk has filled and been written"
        );
        writer.finish().unwrap();
        let chunks = records(&bytes, 8).iter().filter(|r| r.1 == 6).count();
        assert_eq!(chunks, 2);
    }
}
