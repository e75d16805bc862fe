//! Fixed-width two's-complement integers on the stack, for exact
//! computations whose magnitude a bound proves in advance.
//!
//! [`Fixed<N>`] holds an integer in `N` 64-bit limbs (two's complement,
//! little-endian). The arithmetic here *wraps*: an operation "in `n`
//! limbs" computes the exact result modulo `2^(64n)` and sign-extends it
//! to all `N` limbs. Wrapping addition, subtraction and multiplication are
//! ring operations on `Z / 2^(64n)`, so an expression evaluated with them
//! yields the exact result's residue, and when a bound shows that the
//! exact result lies in `(−2^(64n−1), 2^(64n−1))` the residue read as two's
//! complement *is* the exact result, whatever intermediate sums
//! overflowed. The callers prove such bounds before choosing widths
//! ([`cross_bits`], [`cross`], [`dot_sign`], [`side_sign`]) and fall back
//! to big integers ([`super::exact`]) when no width here is enough. No
//! heap allocation happens on these paths.
//!
//! Multipliers are [`Entry`]s: sign and magnitude in at most
//! [`ENTRY_LIMBS`] limbs (rows of the cells' cone).

use num_bigint::{BigInt, Sign as BigSign};

use super::predicates::Sign;

/// The most limbs of an [`Entry`].
pub const ENTRY_LIMBS: usize = 6;
/// [`Entry`] magnitudes are below `2^ENTRY_BITS`.
pub const ENTRY_BITS: u32 = 64 * ENTRY_LIMBS as u32;

/// An integer below `2^ENTRY_BITS` in magnitude, as sign and magnitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Entry {
    /// Whether the value is negative.
    pub neg: bool,
    /// The number of limbs in use (0 for zero).
    pub len: u8,
    /// The magnitude's bit length (0 for zero).
    pub bits: u16,
    /// The magnitude, little-endian.
    pub mag: [u64; ENTRY_LIMBS],
}

impl Entry {
    /// `x` as an entry, `None` when `|x| ≥ 2^ENTRY_BITS`.
    pub fn of(x: &BigInt) -> Option<Entry> {
        if x.bits() > ENTRY_BITS as u64 {
            return None;
        }
        let digits = x.magnitude().to_u64_digits();
        let mut mag = [0u64; ENTRY_LIMBS];
        mag[..digits.len()].copy_from_slice(&digits);
        Some(Entry {
            neg: x.sign() == BigSign::Minus,
            len: digits.len() as u8,
            bits: x.bits() as u16,
            mag,
        })
    }

    /// The negated entry.
    pub fn negated(&self) -> Entry {
        Entry {
            neg: !self.neg && self.len > 0,
            ..*self
        }
    }

    /// Whether the entry is zero.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.len == 0
    }
}

/// An integer modulo `2^(64N)`, read as two's complement (see the module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fixed<const N: usize>(pub [u64; N]);

impl<const N: usize> Default for Fixed<N> {
    fn default() -> Self {
        Self::ZERO
    }
}

/// `ceil(bits / 64)`, at least 1.
#[inline]
pub fn limbs_for(bits: u32) -> usize {
    (bits.div_ceil(64) as usize).max(1)
}

impl<const N: usize> Fixed<N> {
    /// Zero.
    pub const ZERO: Self = Fixed([0; N]);

    /// `x`, sign-extended (`N ≥ 2`).
    pub fn from_i128(x: i128) -> Self {
        let fill = if x < 0 { u64::MAX } else { 0 };
        let mut l = [fill; N];
        l[0] = x as u64;
        if N > 1 {
            l[1] = (x >> 64) as u64;
        }
        Fixed(l)
    }

    /// An entry's value (`N` limbs must hold it with its sign bit).
    #[inline]
    pub fn from_entry(e: &Entry) -> Self {
        debug_assert!((e.bits as usize) < 64 * N);
        let mut l = [0u64; N];
        let k = (e.len as usize).min(N);
        l[..k].copy_from_slice(&e.mag[..k]);
        let p = Fixed(l);
        if e.neg {
            p.neg()
        } else {
            p
        }
    }

    /// Whether the value is zero.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|&x| x == 0)
    }

    /// The same value in `M` limbs: sign-extended when `M ≥ N`, else the
    /// low limbs (the same value when it fits in `M` limbs).
    #[inline]
    pub fn resize<const M: usize>(&self) -> Fixed<M> {
        let fill = if self.is_negative() { u64::MAX } else { 0 };
        let mut l = [fill; M];
        let k = N.min(M);
        l[..k].copy_from_slice(&self.0[..k]);
        Fixed(l)
    }

    /// The same value in `M ≥ N` limbs (sign-extended).
    #[inline]
    pub fn widen<const M: usize>(&self) -> Fixed<M> {
        let fill = if self.is_negative() { u64::MAX } else { 0 };
        let mut l = [fill; M];
        l[..N].copy_from_slice(&self.0);
        Fixed(l)
    }

    /// Whether the top bit is set.
    #[inline]
    pub fn is_negative(&self) -> bool {
        (self.0[N - 1] >> 63) == 1
    }

    /// The sign of the two's-complement value.
    #[inline]
    pub fn sign(&self) -> Sign {
        if self.is_negative() {
            Sign::Negative
        } else if self.is_zero() {
            Sign::Zero
        } else {
            Sign::Positive
        }
    }

    /// Copies the sign of limb `n − 1` into limbs `n..N`.
    #[inline]
    fn sign_extend(&mut self, n: usize) {
        let fill = if (self.0[n - 1] >> 63) == 1 {
            u64::MAX
        } else {
            0
        };
        for l in &mut self.0[n..] {
            *l = fill;
        }
    }

    /// `self + o` in `n` limbs (sign-extended).
    #[inline]
    pub fn add_n(&self, o: &Self, n: usize) -> Self {
        let mut out = *self;
        let mut carry = false;
        for i in 0..n {
            let (s, c1) = self.0[i].overflowing_add(o.0[i]);
            let (s, c2) = s.overflowing_add(carry as u64);
            out.0[i] = s;
            carry = c1 | c2;
        }
        out.sign_extend(n);
        out
    }

    /// `self − o` in `n` limbs (sign-extended).
    #[inline]
    pub fn sub_n(&self, o: &Self, n: usize) -> Self {
        let mut out = *self;
        let mut borrow = false;
        for i in 0..n {
            let (s, b1) = self.0[i].overflowing_sub(o.0[i]);
            let (s, b2) = s.overflowing_sub(borrow as u64);
            out.0[i] = s;
            borrow = b1 | b2;
        }
        out.sign_extend(n);
        out
    }

    /// `self + o` (all limbs).
    pub fn add(&self, o: &Self) -> Self {
        self.add_n(o, N)
    }

    /// `self − o` (all limbs).
    pub fn sub(&self, o: &Self) -> Self {
        self.sub_n(o, N)
    }

    /// `−self` (all limbs).
    pub fn neg(&self) -> Self {
        Self::ZERO.sub_n(self, N)
    }

    /// `self · e` in `n` limbs (sign-extended). `self` must be
    /// sign-extended to at least `n` limbs (every value made here is).
    #[inline]
    pub fn mul_entry(&self, e: &Entry, n: usize) -> Self {
        let mut out = Self::ZERO;
        mac(&mut out.0[..n], &self.0[..n], e, false);
        out.sign_extend(n);
        out
    }

    /// `self · a` (all limbs).
    pub fn mul_i128(&self, a: i128) -> Self {
        let m = a.unsigned_abs();
        let mut mag = [0u64; ENTRY_LIMBS];
        mag[0] = m as u64;
        mag[1] = (m >> 64) as u64;
        let len = if mag[1] != 0 { 2 } else { (mag[0] != 0) as u8 };
        let e = Entry {
            neg: a < 0,
            len,
            bits: (128 - m.leading_zeros()) as u16,
            mag,
        };
        self.mul_entry(&e, N)
    }

    /// The magnitude's limbs and whether the value is negative.
    #[inline]
    pub fn magnitude(&self) -> ([u64; N], bool) {
        if self.is_negative() {
            (self.neg().0, true)
        } else {
            (self.0, false)
        }
    }

    /// The number of bits of the magnitude (0 for zero).
    pub fn bits(&self) -> u32 {
        magnitude_bits(&self.magnitude().0)
    }

    /// The value's top 64 bits: `(t, k)` with `t = ⌊x / 2^k⌋` (rounded
    /// toward −∞, as a big integer's right shift does), `k` the smallest
    /// shift ≥ 0 that leaves at most 64 bits of magnitude. For `f64`
    /// roundings without big integers.
    pub fn top64(&self) -> (i128, u32) {
        let (m, neg) = self.magnitude();
        let bits = magnitude_bits(&m);
        if bits <= 64 {
            let v = m[0] as i128;
            return (if neg { -v } else { v }, 0);
        }
        let k = bits - 64;
        let (limb, off) = ((k / 64) as usize, k % 64);
        let mut t = m[limb] >> off;
        if off > 0 && limb + 1 < N {
            t |= m[limb + 1] << (64 - off);
        }
        let rest = m[..limb].iter().any(|&v| v != 0) || (off > 0 && m[limb] << (64 - off) != 0);
        let t = t as i128;
        // ⌊−y / 2^k⌋ = −⌈y / 2^k⌉
        (if neg { -(t + rest as i128) } else { t }, k)
    }

    /// The value as a big integer.
    pub fn to_bigint(&self) -> BigInt {
        let (m, neg) = self.magnitude();
        let mut digits: Vec<u32> = Vec::with_capacity(2 * N);
        for v in m {
            digits.push(v as u32);
            digits.push((v >> 32) as u32);
        }
        let s = if neg { BigSign::Minus } else { BigSign::Plus };
        BigInt::from_slice(s, &digits)
    }
}

/// The number of bits of a magnitude's limbs (0 for zero).
fn magnitude_bits(m: &[u64]) -> u32 {
    match m.iter().rposition(|&v| v != 0) {
        Some(p) => 64 * p as u32 + (64 - m[p].leading_zeros()),
        None => 0,
    }
}

/// `acc + x · e` (or `acc − x · e` when `subtract`) modulo `2^(64 n)`,
/// `n = acc.len() ≤ x.len()`, for `x` in two's complement, sign-extended
/// to at least `n` limbs. The limbs of `acc` above `n` are left alone.
#[inline(always)]
fn mac(acc: &mut [u64], x: &[u64], e: &Entry, subtract: bool) {
    let n = acc.len();
    let x = &x[..n];
    let k = (e.len as usize).min(n);
    if e.neg != subtract {
        for j in 0..k {
            let b = e.mag[j] as u128;
            let mut carry: u128 = 0;
            for i in 0..n - j {
                // carry < 2^64 + 1 and x·b ≤ (2^64 − 1)²: no overflow
                let p = x[i] as u128 * b + carry;
                let (d, bw) = acc[i + j].overflowing_sub(p as u64);
                acc[i + j] = d;
                carry = (p >> 64) + bw as u128;
            }
        }
    } else {
        for j in 0..k {
            let b = e.mag[j] as u128;
            let mut carry: u128 = 0;
            for i in 0..n - j {
                // at most (2^64 − 1)² + 2 (2^64 − 1) = 2^128 − 1
                let t = x[i] as u128 * b + acc[i + j] as u128 + carry;
                acc[i + j] = t as u64;
                carry = t >> 64;
            }
        }
    }
}

/// `⌈log2 t!⌉` for `t ≤ 6`.
const LOG_FACT: [u32; 7] = [0, 0, 1, 3, 5, 7, 10];

/// The column bounds of five rows: `b_c` with every `|a_ic| < 2^(b_c)`.
fn column_bits(rows: &[&[Entry; 6]; 5]) -> [u32; 6] {
    std::array::from_fn(|c| rows.iter().map(|r| r[c].bits as u32).max().unwrap_or(0))
}

/// The row bound of a row: `b` with every `|a_c| < 2^b`.
fn row_bits(r: &[Entry; 6]) -> u32 {
    r.iter().map(|e| e.bits as u32).max().unwrap_or(0)
}

/// A bound `B` on the generalised cross product of five rows (as
/// [`super::exact::cross`], `d = 6`): every entry is below `2^B` in
/// magnitude. An entry is a 5×5 minor, whose Laplace expansion has `5!`
/// terms (`5! < 2^7`), each a product of one entry per row and per column.
/// With `|a_ic| < 2^(b_c)` for column `c` a term on the columns `S` is
/// below `Π_S 2^(b_c)`, and with `|a_ic| < 2^(r_i)` for row `i` below
/// `Π_i 2^(r_i)`: `B = 7 + min(Σ_c b_c − min_c b_c, Σ_i r_i)`. The row
/// bound is the smaller one when one row is much longer than the others
/// (a clipped portal's edge among short ones): it charges the long row
/// once, the column bound once per column.
pub fn cross_bits(rows: &[&[Entry; 6]; 5]) -> u32 {
    let bits = column_bits(rows);
    let by_columns = bits.iter().sum::<u32>() - bits.iter().min().copied().unwrap_or(0);
    let by_rows = rows.iter().map(|r| row_bits(r)).sum::<u32>();
    by_columns.min(by_rows) + LOG_FACT[5]
}

/// The mask lists of the Laplace expansion: subsets of the six columns by
/// size.
const fn masks_of_size(t: u32) -> [u8; 20] {
    let mut out = [0u8; 20];
    let mut n = 0;
    let mut m = 0u32;
    while m < 64 {
        if m.count_ones() == t {
            out[n] = m as u8;
            n += 1;
        }
        m += 1;
    }
    out
}

const MASKS: [[u8; 20]; 7] = [
    masks_of_size(0),
    masks_of_size(1),
    masks_of_size(2),
    masks_of_size(3),
    masks_of_size(4),
    masks_of_size(5),
    masks_of_size(6),
];
const COUNTS: [usize; 7] = [1, 6, 15, 20, 15, 6, 1];

/// `⌈log2 t!⌉` bits plus the smaller of the `t` largest column bounds
/// `sorted` and the sum `rows` of the `t` rows' bounds, plus the sign bit:
/// the limbs a `t`-row minor needs (capped at `N`; see [`cross_bits`]).
fn level_width<const N: usize>(sorted: &[u32; 6], rows: u32, t: usize) -> usize {
    limbs_for(LOG_FACT[t] + sorted[..t].iter().sum::<u32>().min(rows) + 1).min(N)
}

/// The minors of the last `|mask|` rows on the columns of `mask`, for every
/// mask with at most `rows.len() ≤ 6` columns, each computed in the limbs
/// its bound needs ([`level_width`]). Needs `N` at least the width of the
/// largest level.
fn minors<const N: usize>(rows: &[&[Entry; 6]], minors: &mut [Fixed<N>; 64]) {
    let k = rows.len();
    let mut sorted: [u32; 6] =
        std::array::from_fn(|c| rows.iter().map(|r| r[c].bits as u32).max().unwrap_or(0));
    sorted.sort_unstable_by(|a, b| b.cmp(a));
    let all_rows = rows.iter().map(|r| row_bits(r)).sum::<u32>();
    debug_assert!(
        limbs_for(LOG_FACT[k] + sorted[..k].iter().sum::<u32>().min(all_rows) + 1) <= N,
        "too narrow"
    );
    for c in 0..6 {
        minors[1 << c] = Fixed::from_entry(&rows[k - 1][c]);
    }
    // the bounds of the last `t` rows, summed
    let mut last = row_bits(rows[k - 1]);
    for t in 2..=k {
        let r = rows[k - t];
        last += row_bits(r);
        let n = level_width::<N>(&sorted, last, t);
        for &mask in &MASKS[t][..COUNTS[t]] {
            let mask = mask as usize;
            minors[mask] = level_minor(r, minors, mask, n);
        }
    }
}

/// The minor on the columns of `mask` of row `r` over the rows whose
/// minors are `minors` (Laplace expansion along `r`), in `n` limbs.
#[inline(always)]
fn level_minor<const N: usize>(
    r: &[Entry; 6],
    minors: &[Fixed<N>; 64],
    mask: usize,
    n: usize,
) -> Fixed<N> {
    let mut acc = Fixed::<N>::ZERO;
    let mut pos = 0;
    for c in 0..6 {
        if mask & (1 << c) == 0 {
            continue;
        }
        if !r[c].is_zero() {
            let sub = &minors[mask & !(1 << c)];
            mac(&mut acc.0[..n], &sub.0, &r[c], pos % 2 == 1);
        }
        pos += 1;
    }
    acc.sign_extend(n);
    acc
}

/// The generalised cross product of five rows in `N` limbs: the vector `c`
/// with `h · c = det[rows; h]` for every `h`, the same expansion as
/// [`super::exact::cross`]. Needs `cross_bits(rows) + 1 ≤ 64N`. The minors of `t` rows are computed in
/// the limbs their bound needs (`⌈log2 t!⌉` plus the `t` largest column
/// bounds, plus the sign bit), so small minors cost little.
pub fn cross<const N: usize>(rows: &[&[Entry; 6]; 5]) -> [Fixed<N>; 6] {
    debug_assert!(cross_bits(rows) < 64 * N as u32);
    let mut m = [Fixed::<N>::ZERO; 64];
    minors(rows, &mut m);
    std::array::from_fn(|j| {
        let v = m[63 & !(1 << j)];
        if (5 + j) % 2 == 0 {
            v
        } else {
            v.neg()
        }
    })
}

/// Whether `k ≤ 6` rows are linearly independent (some `k × k` minor is
/// non-zero), exactly: `None` when the minors need more than 40 limbs
/// (rows of entries up to `2^ENTRY_BITS` need at most 37).
pub fn independent(rows: &[&[Entry; 6]]) -> Option<bool> {
    let k = rows.len();
    if k == 0 {
        return Some(true);
    }
    if k > 6 {
        return Some(false);
    }
    let mut sorted: [u32; 6] =
        std::array::from_fn(|c| rows.iter().map(|r| r[c].bits as u32).max().unwrap_or(0));
    sorted.sort_unstable_by(|a, b| b.cmp(a));
    let by_rows = rows.iter().map(|r| row_bits(r)).sum::<u32>();
    let need = limbs_for(LOG_FACT[k] + sorted[..k].iter().sum::<u32>().min(by_rows) + 1);
    fn any_top<const N: usize>(rows: &[&[Entry; 6]]) -> bool {
        let mut m = [Fixed::<N>::ZERO; 64];
        minors(rows, &mut m);
        let t = rows.len();
        MASKS[t][..COUNTS[t]]
            .iter()
            .any(|&x| !m[x as usize].is_zero())
    }
    Some(match need {
        0..=4 => any_top::<4>(rows),
        5..=8 => any_top::<8>(rows),
        9..=16 => any_top::<16>(rows),
        17..=24 => any_top::<24>(rows),
        25..=40 => any_top::<40>(rows),
        _ => return None,
    })
}

/// Greedy selection of linearly independent rows, exactly: walks `rows`
/// in order and keeps each row that is independent of those kept before
/// (the first `forced` rows are kept untested), until `want ≤ 6` are kept.
/// Returns the kept indices. Incremental: the minors of the kept rows are
/// kept, and testing a row costs one Laplace level (the new row against the
/// kept rows' minors). `None` when the minors need more than 40 limbs
/// (never for entries below `2^ENTRY_BITS`: at most 37).
///
/// When five rows are wanted and kept, also their cross product
/// ([`cross`] of the kept rows in order, in 32 limbs): the kept rows'
/// top-level minors are those of the rows in reverse order, and reversing
/// five rows is an even permutation.
pub fn greedy_independent(
    rows: &[&[Entry; 6]],
    forced: usize,
    want: usize,
) -> Option<(Vec<usize>, Option<[Fixed<32>; 6]>)> {
    let want = want.min(6);
    let mut top: [u32; 6] =
        std::array::from_fn(|c| rows.iter().map(|r| r[c].bits as u32).max().unwrap_or(0));
    top.sort_unstable_by(|a, b| b.cmp(a));
    // any `want` rows: the bound of the `want` longest
    let mut by_rows: Vec<u32> = rows.iter().map(|r| row_bits(r)).collect();
    by_rows.sort_unstable_by(|a, b| b.cmp(a));
    let longest = by_rows.iter().take(want).sum::<u32>();
    let need = limbs_for(LOG_FACT[want] + top[..want].iter().sum::<u32>().min(longest) + 1);
    Some(match need {
        0..=4 => greedy::<4>(rows, forced, want),
        5..=8 => greedy::<8>(rows, forced, want),
        9..=16 => greedy::<16>(rows, forced, want),
        17..=24 => greedy::<24>(rows, forced, want),
        25..=32 => greedy::<32>(rows, forced, want),
        33..=40 => greedy::<40>(rows, forced, want),
        _ => return None,
    })
}

fn greedy<const N: usize>(
    rows: &[&[Entry; 6]],
    forced: usize,
    want: usize,
) -> (Vec<usize>, Option<[Fixed<32>; 6]>) {
    let mut minors = [Fixed::<N>::ZERO; 64];
    let mut kept: Vec<usize> = Vec::with_capacity(want);
    let mut bits = [0u32; 6];
    // the kept rows' bounds, summed
    let mut kept_rows = 0u32;
    for (idx, r) in rows.iter().enumerate() {
        if kept.len() == want {
            break;
        }
        let t = kept.len() + 1;
        let nb: [u32; 6] = std::array::from_fn(|c| bits[c].max(r[c].bits as u32));
        let mut nonzero = false;
        if t == 1 {
            for c in 0..6 {
                minors[1 << c] = Fixed::from_entry(&r[c]);
                nonzero |= !r[c].is_zero();
            }
        } else {
            let mut sorted = nb;
            sorted.sort_unstable_by(|a, b| b.cmp(a));
            let n = level_width::<N>(&sorted, kept_rows + row_bits(r), t);
            // level t is written in place: it is read only once a row of
            // level t is kept
            for &mask in &MASKS[t][..COUNTS[t]] {
                let mask = mask as usize;
                let m = level_minor(r, &minors, mask, n);
                nonzero |= !m.is_zero();
                minors[mask] = m;
            }
        }
        if idx < forced || nonzero {
            kept.push(idx);
            bits = nb;
            kept_rows += row_bits(r);
        }
    }
    let cross = (want == 5 && kept.len() == 5 && N <= 32).then(|| {
        std::array::from_fn(|j| {
            let v = minors[63 & !(1 << j)].resize::<32>();
            if (5 + j) % 2 == 0 {
                v
            } else {
                v.neg()
            }
        })
    });
    (kept, cross)
}

/// The sign of `a · x` for a row `a` and a vector `x` whose entries are
/// below `2^b`: computed in `⌈(b + A + 4) / 64⌉` limbs of an `M`-limb
/// accumulator for the row's largest entry `2^A` (six terms: 3 more bits,
/// and the sign bit). `None` when that exceeds `M`.
pub fn dot_sign<const N: usize, const M: usize>(
    a: &[Entry; 6],
    x: &[Fixed<N>; 6],
    b: u32,
) -> Option<Sign> {
    let top = a.iter().map(|e| e.bits as u32).max().unwrap_or(0);
    let n = limbs_for(b + top + 4);
    if n > M {
        return None;
    }
    let mut acc = Fixed::<M>::ZERO;
    for i in 0..6 {
        if !a[i].is_zero() {
            if n <= N {
                mac(&mut acc.0[..n], &x[i].0, &a[i], false);
            } else {
                let w: Fixed<M> = x[i].widen();
                mac(&mut acc.0[..n], &w.0, &a[i], false);
            }
        }
    }
    acc.sign_extend(n);
    Some(acc.sign())
}

/// The exact sign of `a · b` for two vectors of entries: each product is
/// below `2^(A + B)` for the largest bit lengths `A`, `B`, the sum of six
/// below `2^(A + B + 3)`; computed in `⌈(A + B + 4) / 64⌉ ≤ 13` limbs.
pub fn dot_entries_sign(a: &[Entry; 6], b: &[Entry; 6]) -> Sign {
    let ta = a.iter().map(|e| e.bits as u32).max().unwrap_or(0);
    let tb = b.iter().map(|e| e.bits as u32).max().unwrap_or(0);
    let n = limbs_for(ta + tb + 4);
    let mut acc = Fixed::<13>::ZERO;
    for i in 0..6 {
        if !a[i].is_zero() && !b[i].is_zero() {
            let x = Fixed::<13>::from_entry(&b[i]);
            mac(&mut acc.0[..n], &x.0, &a[i], false);
        }
    }
    acc.sign_extend(n);
    acc.sign()
}

/// A magnitude in at most `L` limbs, with the number of limbs in use.
#[derive(Clone, Copy)]
struct Mag<const L: usize> {
    neg: bool,
    len: usize,
    limbs: [u64; L],
}

fn mag_of<const N: usize, const L: usize>(x: &Fixed<N>) -> Mag<L> {
    let (m, neg) = x.magnitude();
    let len = m.iter().rposition(|&v| v != 0).map_or(0, |p| p + 1);
    let mut limbs = [0u64; L];
    limbs[..len].copy_from_slice(&m[..len]);
    Mag { neg, len, limbs }
}

/// The limbs of the side products: entries of up to 40 limbs, products of
/// up to 80 (and the sum's carry).
const SIDE_IN: usize = 40;
const SIDE_OUT: usize = 2 * SIDE_IN + 1;

/// The exact sign of `x ⊙ y = Σ_i x_i (J y)_i` (the permuted inner product
/// of Plücker vectors, `J = (4, 5, 3, 2, 0, 1)`), for entries of at most
/// 40 limbs: each product has at most `b_x + b_y` bits for the entries'
/// largest bit lengths, the sum of six at most 3 more, computed in
/// `⌈(b_x + b_y + 4) / 64⌉ ≤ 81` limbs. `None` when an entry is longer.
pub fn side_sign<const A: usize, const B: usize>(
    x: &[Fixed<A>; 6],
    y: &[Fixed<B>; 6],
) -> Option<Sign> {
    const J: [usize; 6] = [4, 5, 3, 2, 0, 1];
    let bx = x.iter().map(|v| v.bits()).max().unwrap_or(0);
    let by = y.iter().map(|v| v.bits()).max().unwrap_or(0);
    if limbs_for(bx) > SIDE_IN || limbs_for(by) > SIDE_IN {
        return None;
    }
    let n = limbs_for(bx + by + 4);
    let mut acc = Fixed::<SIDE_OUT>::ZERO;
    for i in 0..6 {
        let (a, b) = (&x[i], &y[J[i]]);
        if a.is_zero() || b.is_zero() {
            continue;
        }
        let ma: Mag<SIDE_IN> = mag_of(a);
        let mb: Mag<SIDE_IN> = mag_of(b);
        let mut p = Fixed::<SIDE_OUT>::ZERO;
        for j in 0..mb.len {
            let bj = mb.limbs[j] as u128;
            let mut carry: u128 = 0;
            for k in 0..ma.len {
                let t = ma.limbs[k] as u128 * bj + p.0[k + j] as u128 + carry;
                p.0[k + j] = t as u64;
                carry = t >> 64;
            }
            p.0[ma.len + j] = carry as u64;
        }
        acc = if ma.neg != mb.neg {
            acc.sub_n(&p, n)
        } else {
            acc.add_n(&p, n)
        };
    }
    Some(acc.sign())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::exact;

    use crate::test_stream as stream;

    /// `top64` is a big integer's right shift by the excess over 64 bits,
    /// at the edges (powers of two and their neighbours, both signs, one
    /// and several limbs) and on random values.
    #[test]
    fn top64_is_the_big_integer_shift() {
        let check = |x: &BigInt| {
            let f = Fixed::<4>(std::array::from_fn(|i| {
                let m: BigInt = x >> (64 * i);
                let (_, d) = (m & BigInt::from(u64::MAX)).to_u64_digits();
                d.first().copied().unwrap_or(0)
            }));
            assert_eq!(&f.to_bigint(), x);
            let bits = x.bits();
            let k = bits.saturating_sub(64);
            let want: BigInt = x >> k as usize;
            let (t, got_k) = f.top64();
            assert_eq!((BigInt::from(t), got_k as u64), (want, k), "{x}");
        };
        let one = BigInt::from(1);
        for p in [0usize, 1, 63, 64, 65, 127, 128, 129, 190] {
            for d in [-1i32, 0, 1] {
                let v: BigInt = (&one << p) + BigInt::from(d);
                check(&v);
                check(&-v);
            }
        }
        let mut next = stream(0x2545_f491_4f6c_dd1d);
        for _ in 0..2000 {
            let limbs = 1 + next() % 3;
            let mut v = BigInt::from(0);
            for _ in 0..limbs {
                v = (v << 64usize) + BigInt::from(next() >> (next() % 64));
            }
            check(&v);
            check(&-v);
        }
    }

    /// Big-integer rows as fixed-width entries (each must fit).
    fn entries_of(rows: &[[BigInt; 6]]) -> Vec<[Entry; 6]> {
        rows.iter()
            .map(|r| std::array::from_fn(|c| Entry::of(&r[c]).expect("fits")))
            .collect()
    }

    /// A value of exactly `bits` bits (or zero), of either sign; every
    /// fourth one all ones (carries through every limb).
    fn value(next: &mut impl FnMut() -> u64, bits: u32) -> BigInt {
        if bits == 0 {
            return BigInt::from(0);
        }
        let ones = next() % 4 == 0;
        let mut v = BigInt::from(1);
        for _ in 1..bits {
            let bit = if ones { 1 } else { next() % 2 };
            v = (v << 1usize) + BigInt::from(bit);
        }
        if next() % 2 == 0 {
            -v
        } else {
            v
        }
    }

    fn jmap(x: &[BigInt; 6]) -> [BigInt; 6] {
        [
            x[4].clone(),
            x[5].clone(),
            x[3].clone(),
            x[2].clone(),
            x[0].clone(),
            x[1].clone(),
        ]
    }

    #[test]
    fn ring_operations_agree_with_big_integers() {
        let mut next = stream(0x2545_f491_4f6c_dd1d);
        let modulus = BigInt::from(1) << 512usize;
        let wrap = |v: BigInt| {
            // the two's-complement reading of v mod 2^512
            let r = ((v % &modulus) + &modulus) % &modulus;
            if r >= (&modulus >> 1usize) {
                r - &modulus
            } else {
                r
            }
        };
        for case in 0..3000 {
            let bits: [u32; 3] = std::array::from_fn(|_| (next() % 385) as u32);
            let v: [BigInt; 3] = std::array::from_fn(|i| value(&mut next, bits[i]));
            let e: [Entry; 3] = std::array::from_fn(|i| Entry::of(&v[i]).expect("fits"));
            for i in 0..3 {
                assert_eq!(e[i].bits as u64, v[i].bits());
                assert_eq!(Fixed::<8>::from_entry(&e[i]).to_bigint(), v[i]);
            }
            let a = Fixed::<8>::from_entry(&e[0]);
            // a·b has up to 768 bits: in 8 limbs it wraps
            let ab = a.mul_entry(&e[1], 8);
            assert_eq!(ab.to_bigint(), wrap(&v[0] * &v[1]), "case {case}");
            let w = Fixed::<16>::from_entry(&e[0]);
            let abw = w.mul_entry(&e[1], 16);
            assert_eq!(abw.to_bigint(), &v[0] * &v[1], "case {case}");
            // in fewer limbs: the residue, sign-extended
            let n = limbs_for(bits[0] + bits[1] + 1);
            let abn = w.mul_entry(&e[1], n);
            assert_eq!(abn.to_bigint(), &v[0] * &v[1], "case {case}: {n} limbs");
            let abc = abw.mul_entry(&e[2], 16);
            let m16 = BigInt::from(1) << 1024usize;
            let exact3 = &v[0] * &v[1] * &v[2];
            let r = ((&exact3 % &m16) + &m16) % &m16;
            let r = if r >= (&m16 >> 1usize) { r - &m16 } else { r };
            assert_eq!(abc.to_bigint(), r, "case {case}");
            let s = abw.add(&Fixed::from_entry(&e[2]));
            assert_eq!(s.to_bigint(), &v[0] * &v[1] + &v[2]);
            let d = Fixed::<16>::from_entry(&e[2]).sub(&abw);
            assert_eq!(d.to_bigint(), &v[2] - &v[0] * &v[1]);
            assert_eq!(abw.neg().to_bigint(), -(&v[0] * &v[1]));
            assert_eq!(abw.sign(), exact::sign(&(&v[0] * &v[1])));
            assert_eq!(abw.bits() as u64, (&v[0] * &v[1]).bits(), "case {case}");
            assert_eq!(e[1].negated().neg, v[1] > BigInt::from(0));
        }
        for x in [i128::MAX, i128::MIN + 1, -1, 1, 0, i128::MIN] {
            let f = Fixed::<8>::from_i128(x);
            assert_eq!(f.to_bigint(), BigInt::from(x));
            for y in [i128::MAX, i128::MIN + 1, -1, i128::MIN] {
                assert_eq!(
                    f.mul_i128(y).to_bigint(),
                    BigInt::from(x) * BigInt::from(y),
                    "{x} {y}"
                );
            }
        }
        assert!(Entry::of(&(BigInt::from(1) << 384usize)).is_none());
        assert!(Entry::of(&((BigInt::from(1) << 384usize) - 1)).is_some());
    }

    /// Cross products, dot signs and side signs in fixed width agree with
    /// the big integers for rows up to the widths' bounds: maximal entries
    /// (all ones) with random signs, dependent rows (exact zeros), zero
    /// columns, and random sizes; the bound [`cross_bits`] holds.
    #[test]
    fn cross_dot_and_side_agree_with_big_integers_near_the_bounds() {
        let mut next = stream(0x9e37_79b9_7f4a_7c15);
        let mut checked = [0usize; 3];
        for case in 0..900 {
            let top = [20u32, 64, 65, 127, 128, 200, 300, 384][case % 8];
            let mut rows: Vec<[BigInt; 6]> = (0..5)
                .map(|_| {
                    std::array::from_fn(|_| {
                        let b = match case % 3 {
                            0 => top,
                            1 => (next() % top as u64) as u32 + 1,
                            _ => {
                                if next() % 3 == 0 {
                                    0
                                } else {
                                    top
                                }
                            }
                        };
                        value(&mut next, b)
                    })
                })
                .collect();
            if case % 7 == 0 {
                // a dependent row: every 5×5 minor vanishes
                let (a, b) = (rows[0].clone(), rows[1].clone());
                rows[4] = std::array::from_fn(|c| (&a[c] >> 1usize) - (&b[c] >> 1usize));
                rows[0] = std::array::from_fn(|c| &rows[4][c] * 2 + &b[c]);
                if rows[0].iter().chain(&rows[4]).any(|v| v.bits() > 384) {
                    continue;
                }
            }
            let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
            let want = exact::cross(&refs, 6);
            let ents = entries_of(&rows);
            let er: [&[Entry; 6]; 5] = std::array::from_fn(|i| &ents[i]);
            let bound = cross_bits(&er);
            for w in &want {
                assert!(w.bits() <= bound as u64, "case {case}: bound {bound}");
            }
            let h: [BigInt; 6] = std::array::from_fn(|_| value(&mut next, top));
            let he: [Entry; 6] = std::array::from_fn(|c| Entry::of(&h[c]).expect("fits"));
            let dot = exact::dot(&h, &want, 6);
            let side = exact::dot(&want, &jmap(&want), 6);
            macro_rules! check {
                ($n:literal, $k:literal) => {
                    if bound < 64 * $n {
                        let x = cross::<$n>(&er);
                        for j in 0..6 {
                            assert_eq!(x[j].to_bigint(), want[j], "case {case} N {}", $n);
                        }
                        match dot_sign::<$n, { $n + 7 }>(&he, &x, bound) {
                            Some(s) => assert_eq!(s, exact::sign(&dot), "case {case}"),
                            None => assert!(
                                limbs_for(bound + top + 4) > $n + 7,
                                "case {case}: declined"
                            ),
                        }
                        match dot_sign::<$n, $n>(&he, &x, bound) {
                            Some(s) => assert_eq!(s, exact::sign(&dot), "case {case}"),
                            None => assert!(limbs_for(bound + top + 4) > $n),
                        }
                        let s = side_sign(&x, &x).expect("fits");
                        assert_eq!(s, exact::sign(&side), "case {case}");
                        checked[$k] += 1;
                    }
                };
            }
            check!(8, 0);
            check!(20, 1);
            check!(40, 2);
        }
        assert!(checked.iter().all(|&c| c > 100), "{checked:?}");
    }

    /// One long row among short ones (a clipped portal's edge among its
    /// neighbours'): the row bound of [`cross_bits`] and of the Laplace
    /// levels is then the smaller, and the cross product computed in the
    /// narrowest width it allows, the rank and the greedy choice all agree
    /// with the big integers. Entries are all ones in a quarter of the
    /// rows, so products come near the bound.
    #[test]
    fn one_long_row_among_short_ones_uses_the_row_bound() {
        let mut next = stream(0x005e_ed0f_1a2b_3c4d);
        let (mut by_rows, mut dependent) = (0, 0);
        for case in 0..600 {
            let long = [130u32, 200, 300, 384][case % 4];
            let short = [1u32, 20, 40, 64][(case / 4) % 4];
            let at = (next() % 5) as usize;
            let mut rows: Vec<[BigInt; 6]> = (0..5)
                .map(|i| {
                    let b = if i == at { long } else { short };
                    std::array::from_fn(|_| {
                        if next() % 5 == 0 {
                            BigInt::from(0)
                        } else {
                            value(&mut next, b)
                        }
                    })
                })
                .collect();
            if case % 5 == 0 {
                // a short row repeated: every 5×5 minor vanishes
                let (i, j) = ((at + 1) % 5, (at + 2) % 5);
                rows[j] = rows[i].clone();
            }
            let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
            let want = exact::cross(&refs, 6);
            let rank = exact::rank(&refs, 6);
            if rank < 5 {
                dependent += 1;
            }
            let ents = entries_of(&rows);
            let er: [&[Entry; 6]; 5] = std::array::from_fn(|i| &ents[i]);
            let bound = cross_bits(&er);
            let cols = column_bits(&er);
            if bound < cols.iter().sum::<u32>() - cols.iter().min().expect("six") + LOG_FACT[5] {
                by_rows += 1;
            }
            for w in &want {
                assert!(w.bits() <= bound as u64, "case {case}: bound {bound}");
            }
            macro_rules! narrowest {
                ($($n:literal),*) => {{
                    let mut done = false;
                    $(
                        if !done && bound < 64 * $n {
                            let x = cross::<$n>(&er);
                            for j in 0..6 {
                                assert_eq!(x[j].to_bigint(), want[j], "case {case} N {}", $n);
                            }
                            done = true;
                        }
                    )*
                    assert!(done, "case {case}: bound {bound}");
                }};
            }
            narrowest!(1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 12, 16, 20, 24, 28, 32);
            let all: Vec<&[Entry; 6]> = er.to_vec();
            assert_eq!(independent(&all), Some(rank == 5), "case {case}");
            for k in 1..5 {
                let sub: Vec<&[BigInt; 6]> = rows[5 - k..].iter().collect();
                let ind = exact::rank(&sub, 6) == k;
                assert_eq!(
                    independent(&all[5 - k..]),
                    Some(ind),
                    "case {case}, {k} rows"
                );
            }
            let (kept, x) = greedy_independent(&all, 0, 5).expect("fits");
            assert_eq!(kept.len(), rank, "case {case}");
            if let Some(x) = x {
                for j in 0..6 {
                    assert_eq!(x[j].to_bigint(), want[j], "case {case}");
                }
            }
        }
        assert!(by_rows > 300, "{by_rows}");
        assert!(dependent > 60, "{dependent}");
    }

    /// Values at the edge of each width: a two-row minor `2xy` with
    /// `|x| < 2^bx`, `|y| < 2^by` and `bx + by + 2` one more than a multiple
    /// of 64 (so the sign bit, or the `⌈log2 2!⌉` bit, needs the next
    /// limb), a dot product of six equal-signed terms near `6 · 2^(A+B)`
    /// with `A + B + 4 = 64m + 1`, and the same for side products. A width
    /// one bit short would wrap and flip a sign or a value here.
    #[test]
    fn widths_hold_values_at_their_bounds() {
        let ones = |b: u32| -> BigInt { (BigInt::from(1) << b as usize) - 1 };
        for (bx, by) in [(64u32, 63u32), (63, 64), (127, 128), (100, 91), (200, 247)] {
            let (x, y) = (ones(bx), ones(by));
            let z = BigInt::from(0);
            let one = BigInt::from(1);
            for flip in [false, true] {
                let sx = if flip { -x.clone() } else { x.clone() };
                let rows: Vec<[BigInt; 6]> = vec![
                    [
                        z.clone(),
                        z.clone(),
                        one.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                    ],
                    [
                        z.clone(),
                        z.clone(),
                        z.clone(),
                        one.clone(),
                        z.clone(),
                        z.clone(),
                    ],
                    [
                        z.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                        one.clone(),
                        z.clone(),
                    ],
                    [
                        sx.clone(),
                        y.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                    ],
                    [
                        -sx.clone(),
                        y.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                        z.clone(),
                    ],
                ];
                let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
                let want = exact::cross(&refs, 6);
                assert_eq!(want[5].bits(), (bx + by + 1) as u64);
                let ents: Vec<[Entry; 6]> = rows
                    .iter()
                    .map(|r| std::array::from_fn(|c| Entry::of(&r[c]).expect("fits")))
                    .collect();
                let er: [&[Entry; 6]; 5] = std::array::from_fn(|i| &ents[i]);
                let got = cross::<16>(&er);
                for j in 0..6 {
                    assert_eq!(got[j].to_bigint(), want[j], "{bx} {by} {flip}");
                }
            }
        }
        for (a, b) in [(64u32, 61u32), (61, 64), (120, 133), (255, 258), (1, 124)] {
            let av = ones(a);
            let xv = ones(b);
            for neg in [false, true] {
                let e = Entry::of(&if neg { -av.clone() } else { av.clone() }).expect("fits");
                let row = [e; 6];
                let x: [Fixed<16>; 6] = std::array::from_fn(|_| big_to_fixed(&xv));
                let want = if neg { Sign::Negative } else { Sign::Positive };
                assert_eq!(dot_sign::<16, 16>(&row, &x, b), Some(want), "{a} {b}");
                // an accumulator one limb short of the need is refused
                let need = limbs_for(a + b + 4);
                if need == 3 {
                    assert_eq!(dot_sign::<2, 2>(&row, &x.map(|v| v.resize()), b), None);
                }
                // side products: six equal-signed terms
                let y: [Fixed<16>; 6] = std::array::from_fn(|_| {
                    let v: Fixed<16> = big_to_fixed(&av);
                    if neg {
                        v.neg()
                    } else {
                        v
                    }
                });
                assert_eq!(side_sign(&x, &y), Some(want), "{a} {b}");
            }
        }
    }

    /// Dot signs of two entry vectors agree with the big integers, up to
    /// the widest entries, with exact zeros.
    #[test]
    fn entry_dot_signs_agree_with_big_integers() {
        let mut next = stream(0x0bad_cafe_f00d_0001);
        let mut zeros = 0;
        for case in 0..2000 {
            let (ta, tb) = (
                [1u32, 60, 64, 200, 384][case % 5],
                [1u32, 63, 128, 384][case % 4],
            );
            let a: [BigInt; 6] = std::array::from_fn(|_| value(&mut next, ta));
            let mut b: [BigInt; 6] = std::array::from_fn(|_| value(&mut next, tb));
            if case % 3 == 0 {
                // b ⟂ a: b = (a1, −a0, 0, ...) scaled
                b = std::array::from_fn(|i| match i {
                    0 => a[1].clone(),
                    1 => -a[0].clone(),
                    _ => BigInt::from(0),
                });
            }
            let want = exact::sign(&exact::dot(&a, &b, 6));
            if want == Sign::Zero {
                zeros += 1;
            }
            let ea: [Entry; 6] = std::array::from_fn(|i| Entry::of(&a[i]).expect("fits"));
            let Some(eb) = b.iter().map(Entry::of).collect::<Option<Vec<_>>>() else {
                continue;
            };
            let eb: [Entry; 6] = eb.try_into().expect("six");
            assert_eq!(dot_entries_sign(&ea, &eb), want, "case {case}");
        }
        assert!(zeros > 500, "{zeros}");
    }

    /// The independence test agrees with the big integers' rank, for one to
    /// six rows, with and without dependent rows, up to the widest entries.
    #[test]
    fn independence_agrees_with_big_integer_rank() {
        let mut next = stream(0xdead_beef_1234_5677);
        let mut dependent = 0;
        for case in 0..1200 {
            let k = 1 + case % 6;
            let top = [1u32, 30, 64, 200, 384][case % 5];
            let mut rows: Vec<[BigInt; 6]> = (0..k)
                .map(|_| {
                    std::array::from_fn(|_| {
                        let b = if next() % 4 == 0 { 0 } else { top };
                        value(&mut next, b)
                    })
                })
                .collect();
            if k >= 2 && case % 3 == 0 {
                // row k−1 a combination of two others (halved to stay in range)
                let (i, j) = ((next() % (k as u64 - 1)) as usize, 0);
                let r: [BigInt; 6] =
                    std::array::from_fn(|c| (&rows[i][c] >> 1usize) - (&rows[j][c] >> 1usize));
                let r2: [BigInt; 6] = std::array::from_fn(|c| &r[c] * 2 + &rows[j][c]);
                rows[i] = r2;
                rows[k - 1] = r;
                if rows.iter().flatten().any(|v| v.bits() > 384) {
                    continue;
                }
            }
            let refs: Vec<&[BigInt; 6]> = rows.iter().collect();
            let want = exact::rank(&refs, 6) == k;
            if !want {
                dependent += 1;
            }
            let ents = entries_of(&rows);
            let er: Vec<&[Entry; 6]> = ents.iter().collect();
            assert_eq!(independent(&er), Some(want), "case {case}, {k} rows");
        }
        assert!(dependent > 200, "{dependent}");
    }

    /// The incremental greedy keeps the rows the big-integer greedy keeps.
    #[test]
    fn greedy_agrees_with_big_integer_greedy() {
        let mut next = stream(0x1234_5678_9abc_def1);
        let mut crosses = 0;
        for case in 0..400 {
            let top = [2u32, 40, 150, 384][case % 4];
            let m = 3 + case % 9;
            let mut rows: Vec<[BigInt; 6]> = (0..m)
                .map(|_| {
                    std::array::from_fn(|_| {
                        let b = if next() % 3 == 0 { 0 } else { top };
                        value(&mut next, b)
                    })
                })
                .collect();
            // repeated and combined rows
            if m > 4 {
                rows[2] = rows[0].clone();
                rows[4] =
                    std::array::from_fn(|c| (&rows[1][c] >> 2usize) - (&rows[3][c] >> 2usize));
            }
            let (forced, want) = ((case % 2), 5 + case % 2);
            let mut chosen: Vec<usize> = Vec::new();
            for i in 0..m {
                if chosen.len() == want {
                    break;
                }
                chosen.push(i);
                let refs: Vec<&[BigInt; 6]> = chosen.iter().map(|&k| &rows[k]).collect();
                if i >= forced && exact::rank(&refs, 6) < chosen.len() {
                    chosen.pop();
                }
            }
            let ents = entries_of(&rows);
            let er: Vec<&[Entry; 6]> = ents.iter().collect();
            let (kept, cross) = greedy_independent(&er, forced, want).expect("fits");
            assert_eq!(kept, chosen, "case {case}");
            match cross {
                Some(x) => {
                    let refs: Vec<&[BigInt; 6]> = kept.iter().map(|&k| &rows[k]).collect();
                    let want = exact::cross(&refs, 6);
                    for j in 0..6 {
                        assert_eq!(x[j].to_bigint(), want[j], "case {case}");
                    }
                    crosses += 1;
                }
                None => assert!(want != 5 || kept.len() < 5),
            }
        }
        assert!(crosses > 50, "{crosses}");
    }

    /// Side signs with cancellation: `x ⊙ y` exactly zero and ±1 for large
    /// entries (the sign decided by the lowest limb).
    #[test]
    fn side_signs_of_cancelling_products() {
        let mut next = stream(77);
        for case in 0..300 {
            let bits = [60u32, 64, 200, 640, 1000][case % 5];
            let x: [BigInt; 6] = std::array::from_fn(|_| value(&mut next, bits));
            let mut y: [BigInt; 6] = std::array::from_fn(|_| value(&mut next, bits));
            // make x ⊙ y = t for t in {−1, 0, 1}: x0 y4 + ... ; adjust y4
            // (paired with x0) when x0 = ±1 is arranged.
            let mut x = x;
            x[0] = BigInt::from(1);
            y[4] = BigInt::from(0);
            let rest = exact::dot(&x, &jmap(&y), 6);
            let t = (case % 3) as i64 - 1;
            y[4] = BigInt::from(t) - rest;
            assert_eq!(exact::dot(&x, &jmap(&y), 6), BigInt::from(t));
            let fx: [Fixed<40>; 6] = std::array::from_fn(|i| big_to_fixed(&x[i]));
            let fy: [Fixed<40>; 6] = std::array::from_fn(|i| big_to_fixed(&y[i]));
            assert_eq!(
                side_sign(&fx, &fy),
                Some(exact::sign(&BigInt::from(t))),
                "case {case}"
            );
        }
    }

    fn big_to_fixed<const N: usize>(x: &BigInt) -> Fixed<N> {
        let d = x.magnitude().to_u64_digits();
        let mut l = [0u64; N];
        l[..d.len()].copy_from_slice(&d);
        let f = Fixed(l);
        if x.sign() == BigSign::Minus {
            f.neg()
        } else {
            f
        }
    }
}
