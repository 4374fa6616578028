//! The run log's writer: it hands the file whole rows only, often enough that a crash keeps them.

use std::io::{self, Write};
use std::time::{Duration, Instant};

/// How often the rows written so far reach the file, at the latest.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(200);

/// The buffered bytes past which the rows reach the file at once.
const FLUSH_BYTES: usize = 1 << 17;

/// A buffered writer for line-oriented logs that writes to the file only at the end of a line.
///
/// `std::io::BufWriter` writes whenever its buffer is full, so a crash can leave half a row on
/// disk. This writer keeps every byte until a write that ends a line, and then passes all the
/// complete rows to the file when [`FLUSH_INTERVAL`] has passed since the last flush or the
/// buffer is large. The file therefore always ends with a complete row, and at most
/// [`FLUSH_INTERVAL`] of rows are lost when the process dies. The buffer is allocated once, so
/// writing a row does not allocate.
pub struct RowWriter<W: Write> {
    /// The file (or any sink) that receives whole rows.
    inner: W,
    /// Bytes not yet passed on, ending with a partial row or nothing.
    buffer: Vec<u8>,
    /// When the rows last reached `inner`.
    last_flush: Instant,
}

impl<W: Write> RowWriter<W> {
    /// A writer to `inner`, with its buffer allocated.
    pub fn new(inner: W) -> Self {
        RowWriter {
            inner,
            buffer: Vec::with_capacity(2 * FLUSH_BYTES),
            last_flush: Instant::now(),
        }
    }

    /// Passes every complete row to the file; a partial row stays buffered.
    fn write_rows(&mut self) -> io::Result<()> {
        let Some(end) = self.buffer.iter().rposition(|&b| b == b'\n') else {
            return Ok(());
        };
        self.inner.write_all(&self.buffer[..=end])?;
        self.buffer.drain(..=end);
        self.inner.flush()?;
        self.last_flush = Instant::now();
        Ok(())
    }
}

impl<W: Write> Write for RowWriter<W> {
    fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
        self.buffer.extend_from_slice(bytes);
        if bytes.ends_with(b"\n")
            && (self.buffer.len() >= FLUSH_BYTES || self.last_flush.elapsed() >= FLUSH_INTERVAL)
        {
            self.write_rows()?;
        }
        Ok(bytes.len())
    }

    /// Passes the complete rows on and flushes the file (a trailing partial row stays buffered).
    fn flush(&mut self) -> io::Result<()> {
        self.write_rows()?;
        self.inner.flush()
    }
}

impl<W: Write> Drop for RowWriter<W> {
    /// Passes the complete rows on, so that an early return keeps the rows written so far.
    fn drop(&mut self) {
        let _ = self.write_rows();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    /// A sink that records every chunk it receives.
    #[derive(Clone, Default)]
    struct Chunks(Rc<RefCell<Vec<Vec<u8>>>>);

    impl Write for Chunks {
        fn write(&mut self, bytes: &[u8]) -> io::Result<usize> {
            self.0.borrow_mut().push(bytes.to_vec());
            Ok(bytes.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_file_receives_only_whole_rows() {
        let sink = Chunks::default();
        let mut writer = RowWriter::new(sink.clone());
        for row in 0..20_000 {
            write!(writer, "{row}").unwrap();
            write!(writer, ",{}", row * 2).unwrap();
            writeln!(writer).unwrap();
        }
        assert!(
            !sink.0.borrow().is_empty(),
            "a large log reaches the file before the end"
        );
        writer.flush().unwrap();
        let chunks = sink.0.borrow();
        for chunk in chunks.iter() {
            assert_eq!(chunk.last(), Some(&b'\n'), "every chunk ends a row");
        }
        let text: Vec<u8> = chunks.concat();
        assert_eq!(String::from_utf8(text).unwrap().lines().count(), 20_000);
    }

    #[test]
    fn rows_reach_the_file_after_the_interval() {
        let sink = Chunks::default();
        let mut writer = RowWriter::new(sink.clone());
        writeln!(writer, "t,x").unwrap();
        std::thread::sleep(FLUSH_INTERVAL + Duration::from_millis(20));
        writeln!(writer, "0,1").unwrap();
        assert_eq!(sink.0.borrow().concat(), b"t,x\n0,1\n");
    }

    #[test]
    fn a_partial_row_stays_buffered_and_dropping_keeps_whole_rows() {
        let sink = Chunks::default();
        {
            let mut writer = RowWriter::new(sink.clone());
            writeln!(writer, "t,x").unwrap();
            write!(writer, "0,").unwrap();
            writer.flush().unwrap();
            assert_eq!(sink.0.borrow().concat(), b"t,x\n");
            writeln!(writer, "1").unwrap();
        }
        assert_eq!(sink.0.borrow().concat(), b"t,x\n0,1\n");
    }
}
