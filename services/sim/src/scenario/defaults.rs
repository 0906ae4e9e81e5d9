//! What a scenario gets when its file says nothing.

/// The world's bounds when the file gives none.
pub(super) const DEFAULT_BOUNDS: [f64; 4] = [-40.0, -25.0, 40.0, 25.0];

/// Reflectors every 12 m along the bounds, 2 m inside them, when a scenario
/// names none.
pub fn default_reflectors(b: [f64; 4]) -> Vec<[f64; 2]> {
    let (x0, y0, x1, y1) = (b[0] + 2.0, b[1] + 2.0, b[2] - 2.0, b[3] - 2.0);
    let mut out = Vec::new();
    let mut x = x0;
    while x <= x1 {
        out.push([x, y0]);
        out.push([x, y1]);
        x += 12.0;
    }
    out
}
