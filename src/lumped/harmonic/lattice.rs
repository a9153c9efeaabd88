//! Which harmonic orders the harmonic balance keeps: a centrally symmetric set of lattice
//! points, in practice a plus ([`Lattice::plus`]).

/// A centrally symmetric set of lattice points `(k, l)`: rows `|l| <= L`, row `l` holding the
/// stage-1 orders `|k| <= K_|l|`.
///
/// Points are numbered row by row (`l` ascending), `k` ascending within a row, so the mirror
/// `(-k, -l)` of point `p` is point `points - 1 - p`. A full rectangle
/// ([`Lattice::rectangle`]) is the special case of equal rows; a plus keeps long rows only near
/// the axes, because the mixed orders (both `k` and `l` non-zero) need the product of the two
/// stages' fluctuations and reach the lines only through it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Lattice {
    /// `K_|l|` for `|l| = 0..=L`.
    half: Vec<usize>,
    /// First point of row `i = l + L`, and the point count last (`2 L + 2` entries).
    offset: Vec<usize>,
}

impl Lattice {
    /// The lattice with row half-widths `half[|l|]` (`L = half.len() - 1`; at least one row),
    /// each capped by the one before it: half-widths never grow away from `l = 0`, so every
    /// column `k` is one contiguous range of rows `|l| <= L_k` ([`Lattice::column`]).
    pub fn new(half: Vec<usize>) -> Lattice {
        let mut half = if half.is_empty() { vec![0] } else { half };
        for i in 1..half.len() {
            half[i] = half[i].min(half[i - 1]);
        }
        let big_l = half.len() - 1;
        let mut offset = Vec::with_capacity(2 * big_l + 2);
        let mut at = 0;
        for i in 0..=2 * big_l {
            offset.push(at);
            let l = i as i64 - big_l as i64;
            at += 2 * half[l.unsigned_abs() as usize] + 1;
        }
        offset.push(at);
        Lattice { half, offset }
    }

    /// Every `|k| <= k1`, `|l| <= l2`.
    pub fn rectangle(k1: usize, l2: usize) -> Lattice {
        Lattice::new(vec![k1; l2 + 1])
    }

    /// A plus-shaped lattice: rows `|l| <= t` reach `|k| <= k1`, the others `|k| <= t`, up to
    /// `|l| <= l2`.
    pub fn plus(k1: usize, l2: usize, t: usize) -> Lattice {
        Lattice::new(
            (0..=l2)
                .map(|l| if l <= t { k1 } else { t.min(k1) })
                .collect(),
        )
    }

    /// `L`, the largest `|l|`.
    pub fn l_max(&self) -> usize {
        self.half.len() - 1
    }

    /// The largest `|k|` of any row.
    pub fn k_max(&self) -> usize {
        self.half.iter().copied().max().unwrap_or(0)
    }

    /// The number of points.
    pub fn points(&self) -> usize {
        *self.offset.last().unwrap_or(&0)
    }

    /// The number of rows, `2 L + 1`.
    pub fn rows(&self) -> usize {
        2 * self.l_max() + 1
    }

    /// Row `i` (`l = i - L`): its `l`, first point and half-width `K_|l|`.
    pub fn row(&self, i: usize) -> (i64, usize, usize) {
        let l = i as i64 - self.l_max() as i64;
        (l, self.offset[i], self.half[l.unsigned_abs() as usize])
    }

    /// The half-width `K_|l|` of row `l`, if the lattice has that row.
    pub fn half_width(&self, l: i64) -> Option<usize> {
        self.half.get(l.unsigned_abs() as usize).copied()
    }

    /// `L_k`: column `k` holds the rows `|l| <= L_k` (`None` beyond the widest row).
    pub fn column(&self, k: i64) -> Option<usize> {
        let ak = k.unsigned_abs() as usize;
        // Half-widths do not increase with |l|: the rows holding k are a prefix.
        let n = self.half.partition_point(|&h| h >= ak);
        n.checked_sub(1)
    }

    /// The point `(k, l)`, if in the lattice.
    pub fn index(&self, k: i64, l: i64) -> Option<usize> {
        let kh = self.half_width(l)? as i64;
        if k.abs() > kh {
            return None;
        }
        let i = (l + self.l_max() as i64) as usize;
        Some(self.offset[i] + (k + kh) as usize)
    }

    /// Every point as `(k, l, index)`, in index order.
    pub fn iter(&self) -> impl Iterator<Item = (i64, i64, usize)> + '_ {
        (0..self.rows()).flat_map(move |i| {
            let (l, start, kh) = self.row(i);
            (0..=2 * kh).map(move |j| (j as i64 - kh as i64, l, start + j))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_numbered_row_by_row_with_central_mirror() {
        let lat = Lattice::new(vec![3, 1, 0]);
        assert_eq!(lat.points(), 7 + 2 * 3 + 2);
        let pts: Vec<_> = lat.iter().collect();
        assert_eq!(pts.len(), lat.points());
        for (k, l, p) in &pts {
            assert_eq!(lat.index(*k, *l), Some(*p));
            assert_eq!(lat.index(-k, -l), Some(lat.points() - 1 - p));
        }
        assert_eq!(lat.index(2, 1), None);
        assert_eq!(lat.index(0, 3), None);
        assert_eq!(lat.k_max(), 3);
        assert_eq!(lat.l_max(), 2);
        assert_eq!(Lattice::rectangle(2, 1).points(), 15);
        assert_eq!(lat.column(0), Some(2));
        assert_eq!(lat.column(-1), Some(1));
        assert_eq!(lat.column(3), Some(0));
        assert_eq!(lat.column(4), None);
        // Half-widths are capped by the row before.
        assert_eq!(Lattice::new(vec![1, 3]).half_width(1), Some(1));
    }

    #[test]
    fn a_plus_keeps_full_rows_near_the_axis() {
        let lat = Lattice::plus(5, 4, 1);
        assert_eq!(lat.half_width(0), Some(5));
        assert_eq!(lat.half_width(-1), Some(5));
        assert_eq!(lat.half_width(2), Some(1));
        assert_eq!(lat.half_width(5), None);
        assert_eq!(lat.points(), 3 * 11 + 6 * 3);
    }
}
