//! The envelope of every datagram: the fixed header, the HMAC-SHA256 tag, the session check and
//! the replay window; every rejection is counted by kind.
//!
//! A datagram is `header (44 bytes) | payload (payload_len bytes) | tag (32 bytes, when the
//! `MAC` flag is set)`, all little-endian (`docs/bridge.md` gives the table).

use hmac::{Hmac, Mac};
use sha2::Sha256;

use crate::wire::{Reader, Writer};

/// The first four bytes of every datagram.
pub const MAGIC: [u8; 4] = *b"SOTB";
/// The protocol version this crate speaks; a datagram of another version is malformed.
pub const VERSION: u16 = 1;
/// Bytes of the fixed header.
pub const HEADER_LEN: usize = 44;
/// Bytes of the HMAC-SHA256 tag.
pub const MAC_LEN: usize = 32;
/// Flag bit: the datagram ends with an HMAC-SHA256 tag.
pub const FLAG_MAC: u8 = 1;
/// Width of the replay window: how many sequence numbers below the highest one are remembered.
pub const REPLAY_WINDOW: u64 = 64;
/// The largest datagram either side sends or accepts (an IPv4 UDP payload's maximum).
pub const MAX_DATAGRAM: usize = 65_507;

/// The type of a message, the header's byte 6.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Controller to robot: opens a session.
    Hello = 1,
    /// Robot to controller: the robot's joints, period, modes, limits and watchdog.
    Announce = 2,
    /// Controller to robot: the handshake matched; commands follow.
    Start = 3,
    /// Controller to robot: the handshake did not match; the controller leaves.
    Refuse = 4,
    /// Robot to controller: the measured state of one period.
    State = 5,
    /// Controller to robot: the command answering one state.
    Command = 6,
    /// Controller to robot: emergency stop (damp, then disable).
    EStop = 7,
    /// Controller to robot: clean stop (hold, then damp, then disable).
    Stop = 8,
    /// Robot to controller: the robot ended the session, with the reason.
    Stopped = 9,
}

impl Kind {
    /// The kind of a header byte, `None` when unknown.
    pub fn from_byte(byte: u8) -> Option<Kind> {
        Some(match byte {
            1 => Kind::Hello,
            2 => Kind::Announce,
            3 => Kind::Start,
            4 => Kind::Refuse,
            5 => Kind::State,
            6 => Kind::Command,
            7 => Kind::EStop,
            8 => Kind::Stop,
            9 => Kind::Stopped,
            _ => return None,
        })
    }
}

/// The fixed header of a datagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// The message type.
    pub kind: Kind,
    /// Flag bits ([`FLAG_MAC`]).
    pub flags: u8,
    /// The session token agreed by the handshake (0 in `Hello`).
    pub session: u64,
    /// The sender's sequence number: 1 for its first datagram of a session, then one more each.
    pub seq: u64,
    /// The sender's clock when it sent the datagram (ns, monotonic, any origin).
    pub t_send_ns: u64,
    /// The `t_send_ns` of the latest datagram the sender received from its peer (0 if none).
    pub t_echo_ns: u64,
    /// Bytes of payload after the header.
    pub payload_len: u32,
}

/// Why a datagram was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Reject {
    /// Shorter than its header or than the lengths its header announces.
    #[error("truncated")]
    Truncated,
    /// Wrong magic or version, unknown type, trailing bytes, or a payload that does not decode.
    #[error("malformed")]
    Malformed,
    /// No tag where the receiver requires one.
    #[error("unauthenticated")]
    Unauthenticated,
    /// A tag that does not verify with the receiver's key.
    #[error("forged")]
    Forged,
    /// Authentic, but for another session.
    #[error("foreign")]
    Foreign,
    /// A sequence number already received, or older than the replay window.
    #[error("replayed")]
    Replayed,
    /// A sequence number inside the window, not received yet, but older than the newest one.
    #[error("out of order")]
    OutOfOrder,
}

impl Reject {
    /// Every kind, in the order of reports.
    pub const ALL: [Reject; 7] = [
        Reject::Truncated,
        Reject::Malformed,
        Reject::Unauthenticated,
        Reject::Forged,
        Reject::Foreign,
        Reject::Replayed,
        Reject::OutOfOrder,
    ];

    /// A short lowercase name, used in logs and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Reject::Truncated => "truncated",
            Reject::Malformed => "malformed",
            Reject::Unauthenticated => "unauthenticated",
            Reject::Forged => "forged",
            Reject::Foreign => "foreign",
            Reject::Replayed => "replayed",
            Reject::OutOfOrder => "out_of_order",
        }
    }
}

/// Counters of rejected datagrams, one per [`Reject`] kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RejectCounts {
    counts: [u64; 7],
}

impl RejectCounts {
    /// Counts one rejection.
    pub fn record(&mut self, reject: Reject) {
        self.counts[reject as usize] += 1;
    }

    /// The count of one kind.
    pub fn get(&self, reject: Reject) -> u64 {
        self.counts[reject as usize]
    }

    /// All rejections.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The non-zero counters in the order of [`Reject::ALL`].
    pub fn nonzero(&self) -> impl Iterator<Item = (Reject, u64)> + '_ {
        Reject::ALL
            .iter()
            .map(|&r| (r, self.get(r)))
            .filter(|&(_, n)| n > 0)
    }
}

/// The pre-shared key, or none on a link that is loopback-only.
///
/// With a key, every datagram sent carries a tag and every datagram received must carry a valid
/// one. Without a key, tags are neither written nor checked.
#[derive(Clone)]
pub struct Key {
    mac: Option<Hmac<Sha256>>,
}

impl std::fmt::Debug for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.mac.is_some() {
            "Key(set)"
        } else {
            "Key(none)"
        })
    }
}

impl Key {
    /// No key: datagrams are not authenticated (loopback only).
    pub fn none() -> Key {
        Key { mac: None }
    }

    /// A pre-shared key of any length (HMAC hashes keys over 64 bytes; use at least 32 random
    /// bytes).
    pub fn new(secret: &[u8]) -> Key {
        Key {
            mac: Some(
                <Hmac<Sha256> as Mac>::new_from_slice(secret)
                    .expect("HMAC accepts keys of any length"),
            ),
        }
    }

    /// A key written as hexadecimal digits (the form of key files), `None` if it is not hex or
    /// shorter than 16 bytes.
    pub fn from_hex(text: &str) -> Option<Key> {
        let text = text.trim();
        if !text.len().is_multiple_of(2) || text.len() < 32 {
            return None;
        }
        let mut secret = Vec::with_capacity(text.len() / 2);
        for pair in text.as_bytes().chunks_exact(2) {
            let digits = std::str::from_utf8(pair).ok()?;
            secret.push(u8::from_str_radix(digits, 16).ok()?);
        }
        Some(Key::new(&secret))
    }

    /// Whether datagrams are authenticated.
    pub fn is_set(&self) -> bool {
        self.mac.is_some()
    }

    fn tag(&self, bytes: &[u8]) -> Option<[u8; MAC_LEN]> {
        let mut mac = self.mac.clone()?;
        mac.update(bytes);
        Some(mac.finalize().into_bytes().into())
    }

    fn verify(&self, bytes: &[u8], tag: &[u8]) -> bool {
        match self.mac.clone() {
            Some(mut mac) => {
                mac.update(bytes);
                mac.verify_slice(tag).is_ok()
            }
            None => true,
        }
    }
}

/// The sending half of a session: the key, the token and the next sequence number.
#[derive(Debug, Clone)]
pub struct Sealer {
    key: Key,
    /// The session token written into every header.
    pub session: u64,
    next_seq: u64,
}

impl Sealer {
    /// A sender with sequence numbers starting at 1.
    pub fn new(key: Key, session: u64) -> Self {
        Self {
            key,
            session,
            next_seq: 1,
        }
    }

    /// The sequence number the next datagram gets.
    pub fn next_seq(&self) -> u64 {
        self.next_seq
    }

    /// Writes a datagram of `kind` into `out`: header, the payload `write` produces, and the tag.
    /// Returns its length, or `None` when `out` is too small.
    pub fn seal(
        &mut self,
        out: &mut [u8],
        kind: Kind,
        t_send_ns: u64,
        t_echo_ns: u64,
        write: impl FnOnce(&mut Writer),
    ) -> Option<usize> {
        let mut w = Writer::new(out);
        w.put(&MAGIC);
        w.u16(VERSION);
        w.u8(kind as u8);
        w.u8(if self.key.is_set() { FLAG_MAC } else { 0 });
        w.u64(self.session);
        w.u64(self.next_seq);
        w.u64(t_send_ns);
        w.u64(t_echo_ns);
        w.u32(0);
        write(&mut w);
        let payload_len = u32::try_from(w.position().checked_sub(HEADER_LEN)?).ok()?;
        w.patch_u32(40, payload_len);
        if let Some(tag) = self.key.tag(w.written()) {
            w.put(&tag);
        }
        let n = w.finish()?;
        self.next_seq += 1;
        Some(n)
    }
}

/// The receiving half of a session: the key, the expected token, the replay window and the
/// rejection counts.
#[derive(Debug, Clone)]
pub struct Opener {
    key: Key,
    /// The session token datagrams must carry (`None`: any, before the handshake).
    pub session: Option<u64>,
    highest: u64,
    seen: u64,
    /// Rejections so far, by kind.
    pub rejects: RejectCounts,
}

impl Opener {
    /// A receiver for `session` (`None` before the handshake fixes it).
    pub fn new(key: Key, session: Option<u64>) -> Self {
        Self {
            key,
            session,
            highest: 0,
            seen: 0,
            rejects: RejectCounts::default(),
        }
    }

    /// Fixes the session token and restarts the replay window (a new session's numbering).
    pub fn set_session(&mut self, session: u64) {
        self.session = Some(session);
        self.highest = 0;
        self.seen = 0;
    }

    /// Checks a datagram and returns its header and payload, or counts and returns why it is
    /// dropped. The checks run in this order: lengths, magic and version, tag, session, window.
    pub fn open<'a>(&mut self, datagram: &'a [u8]) -> Result<(Header, &'a [u8]), Reject> {
        let result = self.check(datagram, true);
        if let Err(reject) = result {
            self.rejects.record(reject);
        }
        result
    }

    /// Checks a `Hello`: lengths, magic, version and tag as [`Opener::open`], session 0, no
    /// replay window (a new controller process numbers from 1 again; a `Hello` moves nothing).
    pub fn open_hello<'a>(&mut self, datagram: &'a [u8]) -> Result<(Header, &'a [u8]), Reject> {
        let result = self.check(datagram, false).and_then(|(header, payload)| {
            if header.kind != Kind::Hello {
                Err(Reject::Foreign)
            } else if header.session != 0 {
                Err(Reject::Malformed)
            } else {
                Ok((header, payload))
            }
        });
        if let Err(reject) = result {
            self.rejects.record(reject);
        }
        result
    }

    fn check<'a>(
        &mut self,
        datagram: &'a [u8],
        sequenced: bool,
    ) -> Result<(Header, &'a [u8]), Reject> {
        let mut r = Reader::new(datagram);
        let magic = r.array::<4>().ok_or(Reject::Truncated)?;
        let version = r.u16().ok_or(Reject::Truncated)?;
        let kind = r.u8().ok_or(Reject::Truncated)?;
        let flags = r.u8().ok_or(Reject::Truncated)?;
        let session = r.u64().ok_or(Reject::Truncated)?;
        let seq = r.u64().ok_or(Reject::Truncated)?;
        let t_send_ns = r.u64().ok_or(Reject::Truncated)?;
        let t_echo_ns = r.u64().ok_or(Reject::Truncated)?;
        let payload_len = r.u32().ok_or(Reject::Truncated)?;
        if magic != MAGIC || version != VERSION || flags & !FLAG_MAC != 0 {
            return Err(Reject::Malformed);
        }
        let kind = Kind::from_byte(kind).ok_or(Reject::Malformed)?;
        let tag_len = if flags & FLAG_MAC != 0 { MAC_LEN } else { 0 };
        let body = HEADER_LEN + payload_len as usize;
        let expected = body + tag_len;
        if datagram.len() < expected {
            return Err(Reject::Truncated);
        }
        if datagram.len() > expected {
            return Err(Reject::Malformed);
        }
        if self.key.is_set() {
            if tag_len == 0 {
                return Err(Reject::Unauthenticated);
            }
            if !self.key.verify(&datagram[..body], &datagram[body..]) {
                return Err(Reject::Forged);
            }
        }
        if sequenced {
            if let Some(ours) = self.session {
                if session != ours {
                    return Err(Reject::Foreign);
                }
            }
            self.window(seq)?;
        }
        let header = Header {
            kind,
            flags,
            session,
            seq,
            t_send_ns,
            t_echo_ns,
            payload_len,
        };
        Ok((header, &datagram[HEADER_LEN..body]))
    }

    /// The sliding replay window of RFC 4303 §3.4.3: bit `k` of `seen` says `highest - k` arrived.
    fn window(&mut self, seq: u64) -> Result<(), Reject> {
        if seq == 0 {
            return Err(Reject::Malformed);
        }
        if seq > self.highest {
            let shift = seq - self.highest;
            self.seen = if shift >= REPLAY_WINDOW {
                1
            } else {
                (self.seen << shift) | 1
            };
            self.highest = seq;
            return Ok(());
        }
        let age = self.highest - seq;
        if age >= REPLAY_WINDOW || self.seen & (1 << age) != 0 {
            return Err(Reject::Replayed);
        }
        // Remembered so that a second copy counts as replayed, but never applied.
        self.seen |= 1 << age;
        Err(Reject::OutOfOrder)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SECRET: &[u8] = b"0123456789abcdef0123456789abcdef";

    fn datagram(sealer: &mut Sealer, kind: Kind, payload: &[u8]) -> Vec<u8> {
        let mut out = vec![0u8; 256];
        let n = sealer
            .seal(&mut out, kind, 11, 7, |w| w.put(payload))
            .unwrap();
        out.truncate(n);
        out
    }

    fn pair(session: u64) -> (Sealer, Opener) {
        (
            Sealer::new(Key::new(SECRET), session),
            Opener::new(Key::new(SECRET), Some(session)),
        )
    }

    #[test]
    fn an_authentic_datagram_opens_with_its_header_and_payload() {
        let (mut sealer, mut opener) = pair(42);
        let bytes = datagram(&mut sealer, Kind::Stop, b"abc");
        assert_eq!(bytes.len(), HEADER_LEN + 3 + MAC_LEN);
        let (header, payload) = opener.open(&bytes).unwrap();
        assert_eq!(header.kind, Kind::Stop);
        assert_eq!((header.session, header.seq), (42, 1));
        assert_eq!((header.t_send_ns, header.t_echo_ns), (11, 7));
        assert_eq!(payload, b"abc");
        assert_eq!(opener.rejects.total(), 0);
    }

    #[test]
    fn every_prefix_is_truncated_and_never_panics() {
        let (mut sealer, _) = pair(42);
        let bytes = datagram(&mut sealer, Kind::Command, &[5u8; 40]);
        for n in 0..bytes.len() {
            let mut opener = Opener::new(Key::new(SECRET), Some(42));
            assert_eq!(
                opener.open(&bytes[..n]),
                Err(Reject::Truncated),
                "prefix {n}"
            );
            assert_eq!(opener.rejects.get(Reject::Truncated), 1);
        }
    }

    #[test]
    fn bad_magic_version_type_flags_or_trailing_bytes_are_malformed() {
        let (mut sealer, _) = pair(42);
        let good = datagram(&mut sealer, Kind::Stop, b"");
        let mut opener = Opener::new(Key::none(), None);
        for (at, byte) in [(0, b'X'), (4, 9), (6, 0), (6, 200), (7, 0x82)] {
            let mut bad = good.clone();
            bad[at] = byte;
            assert_eq!(opener.open(&bad), Err(Reject::Malformed), "byte {at}");
        }
        let mut long = good.clone();
        long.push(0);
        assert_eq!(opener.open(&long), Err(Reject::Malformed));
        assert_eq!(opener.rejects.get(Reject::Malformed), 6);
    }

    #[test]
    fn garbage_is_rejected_without_panics() {
        // A fixed-seed xorshift: random bytes, and random bytes behind a valid magic.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut opener = Opener::new(Key::new(SECRET), Some(42));
        for round in 0..2000 {
            let len = (round % 150) as usize;
            let mut bytes: Vec<u8> = (0..len)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    state as u8
                })
                .collect();
            if round % 2 == 0 && len >= 6 {
                bytes[..4].copy_from_slice(&MAGIC);
                bytes[4..6].copy_from_slice(&VERSION.to_le_bytes());
            }
            assert!(opener.open(&bytes).is_err());
        }
        assert_eq!(opener.rejects.total(), 2000);
    }

    #[test]
    fn a_datagram_without_a_tag_is_unauthenticated_when_a_key_is_set() {
        let mut plain = Sealer::new(Key::none(), 42);
        let bytes = datagram(&mut plain, Kind::Stop, b"");
        let mut opener = Opener::new(Key::new(SECRET), Some(42));
        assert_eq!(opener.open(&bytes), Err(Reject::Unauthenticated));
        assert_eq!(opener.rejects.get(Reject::Unauthenticated), 1);
    }

    #[test]
    fn a_wrong_key_or_a_flipped_bit_is_forged() {
        let mut other = Sealer::new(Key::new(b"another key of thirty-two bytes!"), 42);
        let (mut sealer, mut opener) = pair(42);
        assert_eq!(
            opener.open(&datagram(&mut other, Kind::Stop, b"")),
            Err(Reject::Forged)
        );
        let mut bytes = datagram(&mut sealer, Kind::Command, b"tau");
        bytes[HEADER_LEN + 1] ^= 1;
        assert_eq!(opener.open(&bytes), Err(Reject::Forged));
        assert_eq!(opener.rejects.get(Reject::Forged), 2);
    }

    #[test]
    fn another_session_is_foreign() {
        let (mut old, _) = pair(41);
        let mut opener = Opener::new(Key::new(SECRET), Some(42));
        assert_eq!(
            opener.open(&datagram(&mut old, Kind::Command, b"")),
            Err(Reject::Foreign)
        );
        assert_eq!(opener.rejects.get(Reject::Foreign), 1);
    }

    #[test]
    fn replays_and_reordering_are_told_apart() {
        let (mut sealer, mut opener) = pair(42);
        let all: Vec<_> = (0..100)
            .map(|_| datagram(&mut sealer, Kind::Command, b""))
            .collect();
        assert!(opener.open(&all[0]).is_ok());
        assert_eq!(opener.open(&all[0]), Err(Reject::Replayed));
        assert!(opener.open(&all[5]).is_ok());
        assert_eq!(opener.open(&all[3]), Err(Reject::OutOfOrder));
        assert_eq!(opener.open(&all[3]), Err(Reject::Replayed));
        assert!(opener.open(&all[99]).is_ok());
        assert_eq!(
            opener.open(&all[20]),
            Err(Reject::Replayed),
            "below the window"
        );
        assert_eq!(opener.open(&all[98]), Err(Reject::OutOfOrder));
        assert_eq!(opener.rejects.get(Reject::Replayed), 3);
        assert_eq!(opener.rejects.get(Reject::OutOfOrder), 2);
    }

    #[test]
    fn without_a_key_tags_are_neither_written_nor_required() {
        let mut sealer = Sealer::new(Key::none(), 42);
        let bytes = datagram(&mut sealer, Kind::Stop, b"");
        assert_eq!(bytes.len(), HEADER_LEN);
        let mut opener = Opener::new(Key::none(), Some(42));
        assert!(opener.open(&bytes).is_ok());
    }

    #[test]
    fn hex_keys_parse_and_short_ones_are_refused() {
        assert!(Key::from_hex(&"ab".repeat(32)).is_some());
        assert!(Key::from_hex("abcd").is_none());
        assert!(Key::from_hex(&"zz".repeat(32)).is_none());
    }
}
