//! The candidate test in vector lanes (docs/decisions.md "Performance", candidates in
//! lanes): f32 copies of the sorted positions in structure-of-arrays form, taken relative to the
//! grid's first cell corner once per step ([`CellGrid::stage`]), let a row's candidates be
//! tested 16 (AVX-512) or 8 (AVX2) at a time against a threshold a little above the radius.
//! The candidates that pass are tested again in f64 exactly as the scalar search tests them
//! (`r² < radius²` on the f64 positions), so the hits, their order and their r² are those of
//! the search without lanes, bit for bit: the f32 test only drops candidates that cannot be
//! hits.
//!
//! Dispatch is by `std::arch`'s runtime detection (`is_x86_feature_detected!`), once per grid,
//! and `#[target_feature]` clones of the gather: no crate. `multiversion` and `pulp` generate
//! the same clones and dispatch; with one kernel of ~30 lines per instruction set, the crate
//! would add a dependency and a macro layer for nothing the standard library lacks.

use super::CellGrid;
use crate::math::Vector;

/// The instruction set the candidate test runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Lanes {
    /// 16 f32 lanes (x86-64 with AVX-512F).
    Avx512,
    /// 8 f32 lanes (x86-64 with AVX2).
    Avx2,
    /// The f64 test one candidate at a time (any CPU; no staged copy).
    #[default]
    Portable,
}

impl Lanes {
    /// The widest set this CPU runs.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let common = std::arch::is_x86_feature_detected!("popcnt")
                && std::arch::is_x86_feature_detected!("bmi1");
            if common && std::arch::is_x86_feature_detected!("avx512f") {
                return Self::Avx512;
            }
            if common
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Self::Avx2;
            }
        }
        Self::Portable
    }

    /// `self` where this CPU runs it, else the widest set it does run.
    pub fn or_supported(self) -> Self {
        let best = Self::detect();
        match (self, best) {
            (Self::Portable, _) => Self::Portable,
            (Self::Avx2, Self::Avx512 | Self::Avx2) => Self::Avx2,
            (Self::Avx512, Self::Avx512) => Self::Avx512,
            _ => best,
        }
    }

    /// Name as `runup` prints it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Avx512 => "avx512",
            Self::Avx2 => "avx2",
            Self::Portable => "portable",
        }
    }
}

/// Coordinates beyond this distance from the grid corner (m) are not staged: the f32 squares
/// of such separations could overflow (a run that far off has failed its checks long before).
const STAGE_LIMIT: f64 = 1e15;

/// The f32 positions of one step (`x[k][i]` = x_i[k] − corner[k]) and the test's threshold.
#[derive(Clone, Debug)]
pub(super) struct Staged<const D: usize> {
    cols: Vec<Vec<f32>>,
    corner: [f64; D],
    /// Thresholds on the f32 r², m² (see [`CellGrid::stage`]): at or above `thr` a candidate
    /// is no hit; below `thr_in` it is one; in between the f64 test decides.
    thr: f32,
    thr_in: f32,
    /// The largest |x − corner| staged, m: the error bound holds for queries within it.
    span: f64,
    /// Address and length of the staged position slice; 0 when nothing is staged.
    of: (usize, usize),
}

impl<const D: usize> Default for Staged<D> {
    fn default() -> Self {
        Self {
            cols: Vec::new(),
            corner: [0.0; D],
            thr: 0.0,
            thr_in: 0.0,
            span: 0.0,
            of: (0, 0),
        }
    }
}

impl<const D: usize> Staged<D> {
    /// Drops the copy (the particles are about to move). Its memory goes too: a step holds
    /// the copy or the sort's permutation, never both (docs/decisions.md "Performance").
    pub fn invalidate(&mut self) {
        self.of = (0, 0);
        self.cols = Vec::new();
    }

    /// Bytes held.
    pub fn heap_bytes(&self) -> usize {
        self.cols.iter().map(|c| c.capacity() * 4).sum()
    }
}

impl<const D: usize> CellGrid<D> {
    /// The instruction set of the candidate test (detected when the grid is made).
    pub fn lanes(&self) -> Lanes {
        self.lanes
    }

    /// Runs the candidate test on `lanes`, or on the widest set this CPU has where it lacks
    /// them. The hits are the same on every set; only the time differs.
    pub fn set_lanes(&mut self, lanes: Lanes) {
        self.lanes = lanes.or_supported();
        self.staged.invalidate();
    }

    /// Copies the sorted positions `pos` into f32 lanes for this step's candidate tests (a no-op
    /// on [`Lanes::Portable`]). Valid until the next sort or [`CellGrid::forget_pairs`]: the
    /// positions must not move in between. A query on another slice, or on a position that
    /// is not finite or lies more than 10¹⁵ m off, runs the f64 test.
    ///
    /// Error bound: with M the largest |x − corner| staged, each f32 coordinate is within
    /// 2⁻²⁴ M of its f64 value, so an f32 separation is within 2⁻²³ M (plus its own rounding)
    /// of the exact one and the f32 r² of a pair at r < radius stays below
    /// (radius + √D 2⁻²³ M)² (1 + 2⁻²¹), and that of a pair at r ≥ radius stays above
    /// (radius − √D 2⁻²³ M)² (1 − 2⁻²¹). The thresholds take (radius ± 2⁻²⁰ M)² (1 ± 2⁻¹⁸):
    /// a candidate between them (a relative band of ~10⁻⁶ around the radius at site scale) gets
    /// the f64 test.
    pub fn stage(&mut self, pos: &[Vector<D>]) {
        self.staged.invalidate();
        if self.lanes == Lanes::Portable || pos.is_empty() {
            return;
        }
        let corner: [f64; D] = std::array::from_fn(|k| self.origin[k] as f64 * self.cell_size);
        let st = &mut self.staged;
        st.cols.resize_with(D, || Vec::with_capacity(pos.len()));
        let mut m = 0.0f64;
        for (k, col) in st.cols.iter_mut().enumerate() {
            for p in pos {
                let v = p[k] - corner[k];
                m = m.max(v.abs());
                col.push(v as f32);
            }
        }
        // NaN compares false: a non-finite coordinate leaves `m` short of the limit test.
        let finite = pos.iter().all(|p| p.iter().all(|v| v.is_finite()));
        if !finite || m >= STAGE_LIMIT {
            return;
        }
        let (out, inner) = (
            self.radius + m * 2f64.powi(-20),
            (self.radius - m * 2f64.powi(-20)).max(0.0),
        );
        st.thr = (out * out * (1.0 + 2f64.powi(-18))) as f32;
        st.thr_in = (inner * inner * (1.0 - 2f64.powi(-18))) as f32;
        st.corner = corner;
        st.span = m;
        st.of = (pos.as_ptr() as usize, pos.len());
    }

    /// The staged columns and the query point in f32, if `pos` is the staged slice and `x`
    /// lies within the staged positions' reach from the corner (a particle's own position
    /// does; a probe point far off runs the f64 test).
    #[inline(always)]
    pub(super) fn staged_for(
        &self,
        pos: &[Vector<D>],
        xi: &Vector<D>,
    ) -> Option<StagedQuery<'_, D>> {
        let st = &self.staged;
        if st.of != (pos.as_ptr() as usize, pos.len()) {
            return None;
        }
        // NaN compares false: a non-finite query runs the f64 test.
        if !(0..D).all(|k| (xi[k] - st.corner[k]).abs() <= st.span) {
            return None;
        }
        let q = std::array::from_fn(|k| (xi[k] - st.corner[k]) as f32);
        Some(StagedQuery {
            cols: std::array::from_fn(|k| st.cols[k].as_slice()),
            xi: q,
            thr: st.thr,
            thr_in: st.thr_in,
        })
    }
}

/// One query's view of the staged copy.
pub(super) struct StagedQuery<'a, const D: usize> {
    cols: [&'a [f32]; D],
    xi: [f32; D],
    thr: f32,
    thr_in: f32,
}

impl<const D: usize> StagedQuery<'_, D> {
    /// Bits t (t < len ≤ 64) of the candidates `start + t`: (surely within the radius,
    /// undecided in f32).
    ///
    /// # Safety
    /// The CPU runs `lanes`, and `start + len` is within the staged columns.
    #[inline(always)]
    pub unsafe fn masks(&self, lanes: Lanes, start: usize, len: usize) -> (u64, u64) {
        #[cfg(target_arch = "x86_64")]
        match lanes {
            // SAFETY: the caller's contract: the CPU runs `lanes`, the range is staged.
            Lanes::Avx512 => return unsafe { self.masks_avx512(start, len) },
            Lanes::Avx2 => return unsafe { self.masks_avx2(start, len) },
            Lanes::Portable => {}
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = lanes;
        self.masks_scalar(start, len)
    }

    /// Packs the candidates `base + t` of the bits of `m` (t < len ≤ 64) into `js` in order;
    /// returns how many.
    ///
    /// # Safety
    /// The CPU runs `lanes`; `js` holds at least 64 entries.
    #[inline(always)]
    pub unsafe fn pack(lanes: Lanes, mut m: u64, base: usize, len: usize, js: &mut [u32]) -> usize {
        #[cfg(target_arch = "x86_64")]
        if lanes == Lanes::Avx512 {
            // SAFETY: the caller's contract: the CPU runs AVX-512F, `js` holds 64 entries.
            return unsafe { pack_avx512(m, base, len, js) };
        }
        let _ = (lanes, len);
        let mut n = 0;
        while m != 0 {
            js[n] = (base + m.trailing_zeros() as usize) as u32;
            m &= m - 1;
            n += 1;
        }
        n
    }

    #[inline(always)]
    fn masks_scalar(&self, start: usize, len: usize) -> (u64, u64) {
        let (mut inside, mut band) = (0u64, 0u64);
        for t in 0..len {
            let mut r2 = 0f32;
            for (k, col) in self.cols.iter().enumerate() {
                let d = self.xi[k] - col[start + t];
                r2 += d * d;
            }
            inside |= u64::from(r2 < self.thr_in) << t;
            band |= u64::from(r2 >= self.thr_in && r2 < self.thr) << t;
        }
        (inside, band)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,popcnt,bmi1")]
    #[inline]
    unsafe fn masks_avx512(&self, start: usize, len: usize) -> (u64, u64) {
        use std::arch::x86_64::*;
        let (thr, thr_in) = (_mm512_set1_ps(self.thr), _mm512_set1_ps(self.thr_in));
        let (mut inside, mut near) = (0u64, 0u64);
        let mut s = 0;
        while s < len {
            let k = (len - s).min(16);
            let lm: __mmask16 = (((1u32 << k) - 1) & 0xffff) as u16;
            let mut r2 = _mm512_setzero_ps();
            for (d, col) in self.cols.iter().enumerate() {
                // SAFETY: lanes ≥ k are masked, neither read nor faulted on; the first k lie
                // within the staged column (`start + len` is within it, by the contract).
                let v = unsafe { _mm512_maskz_loadu_ps(lm, col.as_ptr().add(start + s)) };
                let dx = _mm512_sub_ps(_mm512_set1_ps(self.xi[d]), v);
                r2 = _mm512_fmadd_ps(dx, dx, r2);
            }
            inside |= u64::from(_mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(lm, r2, thr_in)) << s;
            near |= u64::from(_mm512_mask_cmp_ps_mask::<_CMP_LT_OQ>(lm, r2, thr)) << s;
            s += 16;
        }
        (inside, near & !inside)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,popcnt,bmi1")]
    #[inline]
    unsafe fn masks_avx2(&self, start: usize, len: usize) -> (u64, u64) {
        use std::arch::x86_64::*;
        let (thr, thr_in) = (_mm256_set1_ps(self.thr), _mm256_set1_ps(self.thr_in));
        let lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        let (mut inside, mut near) = (0u64, 0u64);
        let mut s = 0;
        while s < len {
            let k = (len - s).min(8) as i32;
            // Lanes below k: their sign bit set, which is what `maskload` reads.
            let lm = _mm256_cmpgt_epi32(_mm256_set1_epi32(k), lane);
            let mut r2 = _mm256_setzero_ps();
            for (d, col) in self.cols.iter().enumerate() {
                // SAFETY: lanes ≥ k have a clear sign bit in `lm` and are not read; the first
                // k lie within the staged column, by the contract.
                let v = unsafe { _mm256_maskload_ps(col.as_ptr().add(start + s), lm) };
                let dx = _mm256_sub_ps(_mm256_set1_ps(self.xi[d]), v);
                r2 = _mm256_fmadd_ps(dx, dx, r2);
            }
            let valid = _mm256_castsi256_ps(lm);
            let a = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(r2, thr_in), valid);
            let b = _mm256_and_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(r2, thr), valid);
            inside |= (_mm256_movemask_ps(a) as u32 as u64) << s;
            near |= (_mm256_movemask_ps(b) as u32 as u64) << s;
            s += 8;
        }
        (inside, near & !inside)
    }
}

/// [`StagedQuery::pack`] by `vpcompressd`, 16 candidates at a time.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,popcnt,bmi1")]
#[inline]
unsafe fn pack_avx512(m: u64, base: usize, len: usize, js: &mut [u32]) -> usize {
    use std::arch::x86_64::*;
    let iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    let mut n = 0;
    let mut s = 0;
    while s < len {
        let k = ((m >> s) & 0xffff) as u16;
        let idx = _mm512_add_epi32(_mm512_set1_epi32((base + s) as i32), iota);
        // Packed in the register, then stored whole: `vpcompressd` to memory is microcoded
        // on AMD Zen 4 (~10× slower here). The 16 lanes fit: n ≤ s ≤ 48 and `js` holds 64.
        let packed = _mm512_maskz_compress_epi32(k, idx);
        // SAFETY: 16 entries from n ≤ 48 fit in `js`, which holds 64 (the contract).
        unsafe { _mm512_storeu_si512(js.as_mut_ptr().add(n).cast(), packed) };
        n += k.count_ones() as usize;
        s += 16;
    }
    n
}
