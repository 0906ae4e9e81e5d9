//! The shape of a range check, shared by every section.

/// One key's check: its dotted name, its value, and the inclusive range it
/// must be in (NaN never is).
pub(super) type Check = (&'static str, f64, f64, f64);
