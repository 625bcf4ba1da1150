//! The default tables of other wheel layouts, embedded behind their own
//! cargo features (the kiwi's is [`Table::embedded`], feature
//! `embedded-table`): `tables/xdrive.omt` (feature `embedded-xdrive`) and
//! `tables/mecanum.omt`, mecanum `(0.5, 0.4)` (feature `embedded-mecanum`).
//! How they are built is in tables/README.md.

#[cfg(any(feature = "embedded-xdrive", feature = "embedded-mecanum"))]
use super::format::{Aligned, TableData};
use super::lookup::Table;
use crate::layout::Layout;
#[cfg(any(feature = "embedded-xdrive", feature = "embedded-mecanum"))]
use std::sync::OnceLock;

/// The X drive's default table.
#[cfg(feature = "embedded-xdrive")]
static XDRIVE: &Aligned<[u8]> = &Aligned(*include_bytes!("../../tables/xdrive.omt"));

/// Mecanum `(0.5, 0.4)`'s default table.
#[cfg(feature = "embedded-mecanum")]
static MECANUM: &Aligned<[u8]> = &Aligned(*include_bytes!("../../tables/mecanum.omt"));

/// The mecanum layout of the embedded table: half wheelbase and half track.
pub const MECANUM_DEFAULT: (f64, f64) = (0.5, 0.4);

/// Load an embedded table once.
#[cfg(any(feature = "embedded-xdrive", feature = "embedded-mecanum"))]
fn load(cell: &'static OnceLock<Table>, bytes: &'static [u8], name: &str) -> &'static Table {
    cell.get_or_init(|| {
        let data = TableData::from_static(bytes)
            .unwrap_or_else(|e| panic!("the embedded {name} table is valid: {e}"));
        Table::from_data(data).unwrap_or_else(|e| panic!("the embedded {name} table is valid: {e}"))
    })
}

impl Table {
    /// The X drive's default table, embedded in the library (feature
    /// `embedded-xdrive`; `tables/xdrive.omt`).
    #[cfg(feature = "embedded-xdrive")]
    #[must_use]
    pub fn embedded_xdrive() -> &'static Table {
        static T: OnceLock<Table> = OnceLock::new();
        load(&T, &XDRIVE.0, "X drive")
    }

    /// Mecanum `(0.5, 0.4)`'s default table, embedded in the library
    /// (feature `embedded-mecanum`; `tables/mecanum.omt`).
    #[cfg(feature = "embedded-mecanum")]
    #[must_use]
    pub fn embedded_mecanum() -> &'static Table {
        static T: OnceLock<Table> = OnceLock::new();
        load(&T, &MECANUM.0, "mecanum")
    }

    /// The embedded table of `layout`, when this build embeds one (the
    /// kiwi's with feature `embedded-table`, the X drive's with
    /// `embedded-xdrive`, mecanum `(0.5, 0.4)`'s with `embedded-mecanum`):
    /// the one whose layout bounds the same polytope.
    ///
    /// ```
    /// use omnisynth::table::Table;
    /// use omnisynth::Layout;
    /// assert!(Table::embedded_for(&Layout::kiwi()).is_some());
    /// assert!(Table::embedded_for(&Layout::mecanum(0.3, 0.3).unwrap()).is_none());
    /// ```
    #[must_use]
    pub fn embedded_for(layout: &Layout) -> Option<&'static Table> {
        #[cfg(feature = "embedded-table")]
        if layout.is_kiwi() {
            return Some(Table::embedded());
        }
        #[cfg(feature = "embedded-xdrive")]
        if super::lookup::same_polytope(layout, &Layout::xdrive()) {
            return Some(Table::embedded_xdrive());
        }
        #[cfg(feature = "embedded-mecanum")]
        if Layout::mecanum(MECANUM_DEFAULT.0, MECANUM_DEFAULT.1)
            .is_ok_and(|m| super::lookup::same_polytope(layout, &m))
        {
            return Some(Table::embedded_mecanum());
        }
        let _ = layout;
        None
    }
}

#[cfg(test)]
mod tests {
    /// The embedded layout tables decode, record their layouts and answer
    /// for them (run with `--features embedded-xdrive,embedded-mecanum`;
    /// the files themselves are checked by tests/integration/table_layouts.rs
    /// in every build).
    #[cfg(all(feature = "embedded-xdrive", feature = "embedded-mecanum"))]
    #[test]
    fn embedded_layout_tables_decode() {
        use super::*;
        let x = Table::embedded_xdrive();
        assert!(x.check_layout(&Layout::xdrive()).is_ok());
        let m = Table::embedded_mecanum();
        let (a, b) = MECANUM_DEFAULT;
        let mec = Layout::mecanum(a, b).unwrap();
        assert!(m.check_layout(&mec).is_ok());
        assert!(std::ptr::eq(Table::embedded_for(&mec).unwrap(), m));
        assert!(std::ptr::eq(Table::embedded_for(&Layout::xdrive()).unwrap(), x));
        let g = crate::model::Pose::new(1.0, 0.5, 0.3);
        let exact = crate::solver::layouts::solve_relative_with(&mec, &g).unwrap().time();
        assert!((m.cost_relative(&g) - exact).abs() <= 0.02 * exact);
    }
}
