//! ROS 1 bags (format 2.0): the records of a decompressed chunk, walked like an MCAP chunk's.
//!
//! A record is `u32 header_len`, the header (fields `u32 len` + `name=value`), `u32 data_len`, the data. In a
//! chunk, message data records (`op` 0x02, fields `conn` u32 and `time` = u32 secs + u32 nsecs) carry the
//! serialized message as their data; connection records (`op` 0x07, field `conn`) define a connection, their
//! data being another field list (`topic`, `type`, `md5sum`, `message_definition`, ...).

use super::{ChannelKind, ChunkReport, Scanner};

pub const OP_MESSAGE_DATA: u8 = 0x02;
pub const OP_CONNECTION: u8 = 0x07;

/// What the scanner needs of one record's header.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Ros1Header {
    pub op: Option<u8>,
    pub conn: Option<u32>,
    /// `time` in nanoseconds.
    pub time: Option<u64>,
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    b.get(at..at + 4).map(|s| u32::from_le_bytes([s[0], s[1], s[2], s[3]]))
}

/// Parses the fields of a record header; `Err` names what is malformed.
pub fn parse_header(header: &[u8]) -> Result<Ros1Header, String> {
    let mut out = Ros1Header::default();
    let mut pos = 0usize;
    while pos < header.len() {
        let len = le_u32(header, pos).ok_or("header field length cut")? as usize;
        pos += 4;
        let field = header.get(pos..pos.checked_add(len).ok_or("header field too long")?).ok_or("header field cut")?;
        pos += len;
        let eq = field.iter().position(|&b| b == b'=').ok_or("header field without '='")?;
        let (name, value) = (&field[..eq], &field[eq + 1..]);
        match name {
            b"op" if value.len() == 1 => out.op = Some(value[0]),
            b"conn" if value.len() == 4 => out.conn = le_u32(value, 0),
            b"time" if value.len() == 8 => {
                let (secs, nsecs) = (le_u32(value, 0).unwrap_or(0), le_u32(value, 4).unwrap_or(0));
                out.time = Some(secs as u64 * 1_000_000_000 + nsecs as u64);
            }
            _ => {}
        }
    }
    Ok(out)
}

/// One record at `pos`: its header, where its data lies, and where the next record starts; `Err` when the record
/// is cut or malformed.
pub fn record_at(data: &[u8], pos: usize) -> Result<(Ros1Header, std::ops::Range<usize>, usize), String> {
    let cut = |what: &str| format!("record at byte {pos} of {}: {what}", data.len());
    let header_len = le_u32(data, pos).ok_or_else(|| cut("header length cut"))? as usize;
    let header_end = (pos + 4).checked_add(header_len).filter(|&e| e <= data.len()).ok_or_else(|| cut("header cut"))?;
    let header = parse_header(&data[pos + 4..header_end]).map_err(|e| cut(&e))?;
    let data_len = le_u32(data, header_end).ok_or_else(|| cut("data length cut"))? as usize;
    let start = header_end + 4;
    let end = start.checked_add(data_len).filter(|&e| e <= data.len()).ok_or_else(|| cut("data cut"))?;
    Ok((header, start..end, end))
}

impl Scanner {
    /// Walks the records of a decompressed ROS 1 chunk. Whole records only: a cut or malformed record stops the
    /// walk and is reported in `damage`. A connection record for a connection not registered yet defers the
    /// chunk: `unknown_meta` lists every connection record `(0x07, offset, length)` of the chunk and nothing
    /// else is taken; register them and scan again.
    pub fn scan_ros1(&mut self, data: &[u8]) -> ChunkReport {
        let mut report = ChunkReport::default();
        let mut records = Vec::new();
        let mut connections = Vec::new();
        let mut unknown = false;
        let mut pos = 0usize;
        while pos < data.len() {
            match record_at(data, pos) {
                Ok((header, body, next)) => {
                    match header.op {
                        Some(OP_CONNECTION) => {
                            connections.push((OP_CONNECTION, pos, next - pos));
                            if header.conn.is_none_or(|c| !self.knows(c)) {
                                unknown = true;
                            }
                        }
                        Some(OP_MESSAGE_DATA) => records.push((header, body)),
                        _ => {}
                    }
                    pos = next;
                }
                Err(why) => {
                    report.damage = Some(why);
                    break;
                }
            }
        }
        if unknown {
            report.unknown_meta = connections;
            report.damage = None;
            return report;
        }
        for (header, body) in records {
            let (Some(conn), Some(time)) = (header.conn, header.time) else { continue };
            report.messages += 1;
            if let Some(raw) = self.take_message(conn, time, &data[body]) {
                report.raw.push(raw);
            }
        }
        report.consumed = pos;
        report
    }

    /// The kind registered for a channel (Ignore when none).
    pub fn kind_of(&self, id: u32) -> ChannelKind {
        self.kinds.get(&id).copied().unwrap_or(ChannelKind::Ignore)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(name: &str, value: &[u8]) -> Vec<u8> {
        let mut f = ((name.len() + 1 + value.len()) as u32).to_le_bytes().to_vec();
        f.extend_from_slice(name.as_bytes());
        f.push(b'=');
        f.extend_from_slice(value);
        f
    }

    fn record(fields: &[Vec<u8>], data: &[u8]) -> Vec<u8> {
        let header: Vec<u8> = fields.concat();
        let mut r = (header.len() as u32).to_le_bytes().to_vec();
        r.extend(header);
        r.extend_from_slice(&(data.len() as u32).to_le_bytes());
        r.extend_from_slice(data);
        r
    }

    fn time(secs: u32, nsecs: u32) -> Vec<u8> {
        [secs.to_le_bytes(), nsecs.to_le_bytes()].concat()
    }

    fn ros1_pose(secs: u32, x: f64) -> Vec<u8> {
        let mut b = Vec::new();
        b.extend_from_slice(&7u32.to_le_bytes());
        b.extend_from_slice(&secs.to_le_bytes());
        b.extend_from_slice(&5u32.to_le_bytes());
        b.extend_from_slice(&3u32.to_le_bytes());
        b.extend_from_slice(b"map");
        for v in [x, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b
    }

    fn chunk() -> Vec<u8> {
        let mut data = record(
            &[field("op", &[OP_CONNECTION]), field("conn", &4u32.to_le_bytes()), field("topic", b"/uav1/odometry")],
            &[field("type", b"geometry_msgs/PoseStamped"), field("md5sum", b"d3812c3cbc69362b77dc0b19b345f8f5")]
                .concat(),
        );
        for i in 0..5u32 {
            data.extend(record(
                &[
                    field("time", &time(100 + i, 9)),
                    field("conn", &4u32.to_le_bytes()),
                    field("op", &[OP_MESSAGE_DATA]),
                ],
                &ros1_pose(i, i as f64),
            ));
        }
        data
    }

    #[test]
    fn a_chunk_defers_until_its_connection_is_registered_then_yields_its_poses() {
        let data = chunk();
        let mut s = Scanner::new();
        let first = s.scan_ros1(&data);
        assert_eq!(first.messages, 0);
        assert_eq!(first.unknown_meta.len(), 1);
        let (_, off, len) = first.unknown_meta[0];
        let (header, _, next) = record_at(&data, off).unwrap();
        assert_eq!((header.op, header.conn, next - off), (Some(OP_CONNECTION), Some(4), len));
        s.set_channel(4, ChannelKind::Ros1PoseStamped);
        let again = s.scan_ros1(&data);
        assert_eq!((again.messages, again.damage.clone()), (5, None));
        let cols = s.take(4);
        assert_eq!(cols.xyz.iter().map(|p| p[0]).collect::<Vec<_>>(), vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(cols.log_time[2], 102_000_000_009);
        assert_eq!(cols.stamp_ns[2], 2_000_000_005);
    }

    #[test]
    fn a_cut_chunk_keeps_its_whole_records_and_garbage_never_panics() {
        let data = chunk();
        let mut s = Scanner::new();
        s.set_channel(4, ChannelKind::Ros1PoseStamped);
        let cut = s.scan_ros1(&data[..data.len() - 7]);
        assert_eq!(cut.messages, 4);
        assert!(cut.damage.as_deref().unwrap().contains("data cut"), "{:?}", cut.damage);
        let mut x: u64 = 0x2545F4914F6CDD1D;
        for n in 0..1500usize {
            let mut d = data[..n.min(data.len())].to_vec();
            for b in d.iter_mut().skip(n % 17) {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                if x % 5 == 0 {
                    *b = (x >> 24) as u8;
                }
            }
            let _ = s.scan_ros1(&d);
        }
    }
}
