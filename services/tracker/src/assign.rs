//! Optimal one-to-one assignment (Kuhn-Munkres with potentials, O(n^3))
//! for global nearest neighbour: not greedy, so two tracks crossing do not
//! steal each other's measurement.

/// Assigns rows to columns of the `rows x cols` row-major `cost` matrix,
/// minimising the total. Pairs whose cost is at or above `gate` are left
/// unassigned. Returns, per row, the assigned column.
pub fn assign(cost: &[f64], rows: usize, cols: usize, gate: f64) -> Vec<Option<usize>> {
    if rows == 0 || cols == 0 {
        return vec![None; rows];
    }
    // Pad to square; an unassignable pair costs the gate (finite, so the
    // algorithm prefers any gated match over none).
    let n = rows.max(cols);
    let at = |r: usize, c: usize| -> f64 {
        if r < rows && c < cols {
            cost[r * cols + c].min(gate)
        } else {
            gate
        }
    };
    // e-maxx formulation, 1-based with a virtual row/column 0.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = at(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut out = vec![None; rows];
    for j in 1..=n {
        let i = p[j];
        if i >= 1 && i <= rows && j <= cols && cost[(i - 1) * cols + (j - 1)] < gate {
            out[i - 1] = Some(j - 1);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optimal_not_greedy() {
        // Greedy takes (0,0)=1 and is left with (1,1)=10: total 11.
        // Optimal: (0,1)=2 and (1,0)=3: total 5.
        let cost = [1.0, 2.0, 3.0, 10.0];
        assert_eq!(assign(&cost, 2, 2, 100.0), vec![Some(1), Some(0)]);
    }

    #[test]
    fn gated_pairs_stay_unassigned_and_shapes_may_differ() {
        let cost = [1.0, 50.0, 60.0];
        assert_eq!(assign(&cost, 1, 3, 9.0), vec![Some(0)]);
        let cost = [50.0, 1.0, 60.0, 70.0];
        assert_eq!(assign(&cost, 2, 2, 9.0), vec![Some(1), None]);
        assert_eq!(assign(&[], 0, 3, 9.0), Vec::<Option<usize>>::new());
        assert_eq!(assign(&[], 2, 0, 9.0), vec![None, None]);
    }
}
