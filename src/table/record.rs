//! The per-node payload of a table, which is also the GPU builder's output struct.

use crate::error::{fmt_num, Error, Result};
use crate::trajectory::Family;

/// Mask of the family label in [`NodeRecord::label`] (bits 0..8).
pub const LABEL_FAMILY_MASK: u32 = 0xFF;
/// Flag bit in [`NodeRecord::label`]: the goal was solved through its time reversal.
pub const LABEL_REVERSED: u32 = 1 << 8;
/// Reserved bits of [`NodeRecord::label`] (9..16); zero in every valid record.
pub const LABEL_RESERVED_MASK: u32 = 0xFE00;
/// Shift of the family-specific index in [`NodeRecord::label`] (bits 16..32).
pub const LABEL_AUX_SHIFT: u32 = 16;

/// What a table stores at one grid node: 16 bytes, `#[repr(C)]`, no padding,
/// stored little-endian in `.omt` files and usable directly as a GPU buffer
/// element (`struct { time: f32, theta0: f32, y0: f32, label: u32 }` in WGSL).
///
/// `label` packs:
/// * bits 0..8: the family label ([`Family::label`]: 0 spin, 1 roll, 2 shuffle, 3 tangent);
/// * bit 8: the goal was solved through its time reversal ([`LABEL_REVERSED`]);
/// * bits 9..16: reserved, zero;
/// * bits 16..32: a family-specific index (the tangent walk id), see [`NodeRecord::aux`].
///
/// `theta0` and `y0` are the switching-line parameters of the extremal (docs/MATH.md
/// §4), for seeding a refinement; families without them store whatever the
/// builder chose (the format does not interpret them).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct NodeRecord {
    /// Optimal time to reach the node's goal from the identity. Never NaN or
    /// negative in a valid table; `+∞` is allowed (the format gives it no meaning).
    pub time: f32,
    /// Switching-line angle `θ0` of the extremal.
    pub theta0: f32,
    /// Switching-line offset `y0` of the extremal.
    pub y0: f32,
    /// Packed family label, reversal flag and family-specific index (see the type docs).
    pub label: u32,
}

const _: () = assert!(std::mem::size_of::<NodeRecord>() == 16);
const _: () = assert!(std::mem::align_of::<NodeRecord>() == 4);

impl NodeRecord {
    /// Size of one record in bytes (in memory and on disk).
    pub const SIZE: usize = 16;

    /// A record from its parts.
    pub fn new(
        time: f32,
        family: Family,
        reversed: bool,
        aux: u16,
        theta0: f32,
        y0: f32,
    ) -> NodeRecord {
        NodeRecord { time, theta0, y0, label: Self::pack_label(family, reversed, aux) }
    }

    /// The packed `label` word for these parts.
    pub fn pack_label(family: Family, reversed: bool, aux: u16) -> u32 {
        family.label() as u32
            | if reversed { LABEL_REVERSED } else { 0 }
            | (aux as u32) << LABEL_AUX_SHIFT
    }

    /// The raw family label (bits 0..8), whether or not it names a family.
    pub fn family_label(&self) -> u8 {
        (self.label & LABEL_FAMILY_MASK) as u8
    }

    /// The family, or `None` when the label byte names no family.
    pub fn family(&self) -> Option<Family> {
        Family::from_label(self.family_label())
    }

    /// True when the goal was solved through its time reversal (bit 8).
    pub fn reversed(&self) -> bool {
        self.label & LABEL_REVERSED != 0
    }

    /// The family-specific index (bits 16..32; the tangent walk id).
    pub fn aux(&self) -> u16 {
        (self.label >> LABEL_AUX_SHIFT) as u16
    }

    /// The record's on-disk encoding: the four fields, little-endian, in order.
    pub fn to_le_bytes(&self) -> [u8; 16] {
        let mut b = [0u8; 16];
        b[0..4].copy_from_slice(&self.time.to_bits().to_le_bytes());
        b[4..8].copy_from_slice(&self.theta0.to_bits().to_le_bytes());
        b[8..12].copy_from_slice(&self.y0.to_bits().to_le_bytes());
        b[12..16].copy_from_slice(&self.label.to_le_bytes());
        b
    }

    /// Inverse of [`NodeRecord::to_le_bytes`].
    pub fn from_le_bytes(b: &[u8; 16]) -> NodeRecord {
        let w = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        NodeRecord {
            time: f32::from_bits(w(0)),
            theta0: f32::from_bits(w(4)),
            y0: f32::from_bits(w(8)),
            label: w(12),
        }
    }

    /// Check the record can be stored: time not NaN and not negative, a known
    /// family label, reserved label bits zero. `index` is the node index used
    /// in the error message ([`Error::InvalidTable`]).
    pub fn validate(&self, index: u64) -> Result<()> {
        if self.time.is_nan() {
            return Err(Error::table(format!("record {index}: time is NaN")));
        }
        if self.time < 0.0 {
            return Err(Error::table(format!(
                "record {index}: time {} is negative",
                fmt_num(self.time)
            )));
        }
        if self.family().is_none() {
            return Err(Error::table(format!(
                "record {index}: unknown family label {}",
                self.family_label()
            )));
        }
        if self.label & LABEL_RESERVED_MASK != 0 {
            return Err(Error::table(format!(
                "record {index}: reserved label bits set (label 0x{:08x})",
                self.label
            )));
        }
        Ok(())
    }
}

/// Validate every record ([`NodeRecord::validate`]), reporting the first bad one.
pub fn validate_records(records: &[NodeRecord]) -> Result<()> {
    records.iter().enumerate().try_for_each(|(n, r)| r.validate(n as u64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::offset_of;

    #[test]
    fn layout() {
        assert_eq!(std::mem::size_of::<NodeRecord>(), 16);
        assert_eq!(offset_of!(NodeRecord, time), 0);
        assert_eq!(offset_of!(NodeRecord, theta0), 4);
        assert_eq!(offset_of!(NodeRecord, y0), 8);
        assert_eq!(offset_of!(NodeRecord, label), 12);
    }

    #[test]
    fn label_bits() {
        for f in Family::ALL {
            for rev in [false, true] {
                for aux in [0u16, 1, 0x1234, u16::MAX] {
                    let r = NodeRecord::new(1.5, f, rev, aux, -0.25, 0.75);
                    assert_eq!(r.family(), Some(f));
                    assert_eq!(r.reversed(), rev);
                    assert_eq!(r.aux(), aux);
                    assert_eq!(r.label & LABEL_RESERVED_MASK, 0);
                    assert_eq!(r.label, f.label() as u32 | (rev as u32) << 8 | (aux as u32) << 16);
                    assert!(r.validate(0).is_ok());
                    assert_eq!(NodeRecord::from_le_bytes(&r.to_le_bytes()), r);
                    if cfg!(target_endian = "little") {
                        assert_eq!(bytemuck::bytes_of(&r), &r.to_le_bytes());
                    }
                }
            }
        }
    }

    #[test]
    fn validation() {
        let ok = NodeRecord::new(1.0, Family::Roll, false, 3, 0.0, 0.0);
        assert!(NodeRecord { time: f32::INFINITY, ..ok }.validate(0).is_ok());
        assert!(NodeRecord { time: 0.0, ..ok }.validate(0).is_ok());
        let msg = |r: NodeRecord| r.validate(42).unwrap_err().to_string();
        assert!(msg(NodeRecord { time: f32::NAN, ..ok }).contains("record 42: time is NaN"));
        assert!(msg(NodeRecord { time: -1.0, ..ok }).contains("negative"));
        assert!(msg(NodeRecord { time: f32::NEG_INFINITY, ..ok }).contains("negative"));
        assert!(msg(NodeRecord { label: 4, ..ok }).contains("unknown family label 4"));
        assert!(msg(NodeRecord { label: 1 | 1 << 9, ..ok }).contains("reserved"));
        let recs = [ok, ok, NodeRecord { time: f32::NAN, ..ok }];
        assert!(validate_records(&recs).unwrap_err().to_string().contains("record 2"));
    }
}
