//! Little-endian reading and writing of fixed layouts, without panics and without allocation.
//!
//! [`Reader`] returns `None` when the datagram ends too early, so a truncated datagram is an
//! error value, never an out-of-bounds panic; [`Writer`] writes into a buffer allocated once and
//! reports an overflow the same way.

/// A cursor over a received datagram.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, at: 0 }
    }

    /// The bytes not read yet.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    /// The next `n` bytes, or `None` when fewer are left.
    pub fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let end = self.at.checked_add(n)?;
        let slice = self.bytes.get(self.at..end)?;
        self.at = end;
        Some(slice)
    }

    /// The next `N` bytes as an array.
    pub fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N).and_then(|s| s.try_into().ok())
    }

    /// A `u8`.
    pub fn u8(&mut self) -> Option<u8> {
        self.array::<1>().map(|b| b[0])
    }

    /// A little-endian `u16`.
    pub fn u16(&mut self) -> Option<u16> {
        self.array().map(u16::from_le_bytes)
    }

    /// A little-endian `u32`.
    pub fn u32(&mut self) -> Option<u32> {
        self.array().map(u32::from_le_bytes)
    }

    /// A little-endian `u64`.
    pub fn u64(&mut self) -> Option<u64> {
        self.array().map(u64::from_le_bytes)
    }

    /// A little-endian IEEE 754 `f64`.
    pub fn f64(&mut self) -> Option<f64> {
        self.array().map(f64::from_le_bytes)
    }

    /// Fills `out` with consecutive `f64`s.
    pub fn f64s(&mut self, out: &mut [f64]) -> Option<()> {
        let bytes = self.take(out.len().checked_mul(8)?)?;
        for (value, chunk) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            *value = f64::from_le_bytes(chunk.try_into().ok()?);
        }
        Some(())
    }

    /// A name: a `u8` length, then that many bytes of UTF-8.
    pub fn name(&mut self) -> Option<&'a str> {
        let len = self.u8()? as usize;
        std::str::from_utf8(self.take(len)?).ok()
    }
}

/// A cursor writing into a preallocated buffer.
#[derive(Debug)]
pub struct Writer<'a> {
    bytes: &'a mut [u8],
    at: usize,
    overflow: bool,
}

impl<'a> Writer<'a> {
    /// A writer at the start of `bytes`.
    pub fn new(bytes: &'a mut [u8]) -> Self {
        Self {
            bytes,
            at: 0,
            overflow: false,
        }
    }

    /// The number of bytes written, or `None` when the buffer was too small.
    pub fn finish(self) -> Option<usize> {
        (!self.overflow).then_some(self.at)
    }

    /// The bytes written so far.
    pub fn position(&self) -> usize {
        self.at
    }

    /// Writes `data`.
    pub fn put(&mut self, data: &[u8]) {
        match self.bytes.get_mut(self.at..self.at + data.len()) {
            Some(slot) if !self.overflow => {
                slot.copy_from_slice(data);
                self.at += data.len();
            }
            _ => self.overflow = true,
        }
    }

    /// Writes a `u8`.
    pub fn u8(&mut self, value: u8) {
        self.put(&[value]);
    }

    /// Writes a little-endian `u16`.
    pub fn u16(&mut self, value: u16) {
        self.put(&value.to_le_bytes());
    }

    /// Writes a little-endian `u32`.
    pub fn u32(&mut self, value: u32) {
        self.put(&value.to_le_bytes());
    }

    /// Writes a little-endian `u64`.
    pub fn u64(&mut self, value: u64) {
        self.put(&value.to_le_bytes());
    }

    /// Writes a little-endian `f64`.
    pub fn f64(&mut self, value: f64) {
        self.put(&value.to_le_bytes());
    }

    /// Writes consecutive `f64`s.
    pub fn f64s(&mut self, values: &[f64]) {
        for &value in values {
            self.f64(value);
        }
    }

    /// Writes a name: its length as a `u8`, then its bytes; a name over 255 bytes is an overflow.
    pub fn name(&mut self, name: &str) {
        match u8::try_from(name.len()) {
            Ok(len) => {
                self.u8(len);
                self.put(name.as_bytes());
            }
            Err(_) => self.overflow = true,
        }
    }

    /// Overwrites 4 bytes at `at` with a little-endian `u32` (a length known only at the end).
    pub fn patch_u32(&mut self, at: usize, value: u32) {
        match self.bytes.get_mut(at..at + 4) {
            Some(slot) => slot.copy_from_slice(&value.to_le_bytes()),
            None => self.overflow = true,
        }
    }

    /// The buffer, for computing a MAC over what was written.
    pub fn written(&self) -> &[u8] {
        &self.bytes[..self.at]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reader_returns_none_past_the_end() {
        let bytes = [1u8, 0, 2];
        let mut reader = Reader::new(&bytes);
        assert_eq!(reader.u16(), Some(1));
        assert_eq!(reader.u16(), None);
        assert_eq!(reader.u8(), Some(2));
        assert_eq!(reader.u8(), None);
        let mut huge = Reader::new(&bytes);
        assert_eq!(huge.take(usize::MAX), None);
    }

    #[test]
    fn writer_reports_overflow() {
        let mut buffer = [0u8; 9];
        let mut writer = Writer::new(&mut buffer);
        writer.f64(1.5);
        assert_eq!(writer.position(), 8);
        writer.u16(3);
        assert_eq!(writer.finish(), None);
        let mut writer = Writer::new(&mut buffer);
        writer.name(&"x".repeat(300));
        assert_eq!(writer.finish(), None);
    }

    #[test]
    fn round_trip_of_every_width() {
        let mut buffer = [0u8; 64];
        let mut writer = Writer::new(&mut buffer);
        writer.u8(7);
        writer.u16(0xBEEF);
        writer.u32(0xDEAD_BEEF);
        writer.u64(u64::MAX - 1);
        writer.f64s(&[-0.25, f64::MAX]);
        writer.name("l_knee");
        let n = writer.finish().unwrap();
        let mut reader = Reader::new(&buffer[..n]);
        assert_eq!(reader.u8(), Some(7));
        assert_eq!(reader.u16(), Some(0xBEEF));
        assert_eq!(reader.u32(), Some(0xDEAD_BEEF));
        assert_eq!(reader.u64(), Some(u64::MAX - 1));
        let mut pair = [0.0; 2];
        reader.f64s(&mut pair).unwrap();
        assert_eq!(pair, [-0.25, f64::MAX]);
        assert_eq!(reader.name(), Some("l_knee"));
        assert_eq!(reader.remaining(), 0);
    }
}
