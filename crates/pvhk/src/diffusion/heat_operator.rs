//! The implicit-Euler heat operator `A = M + Δt·L` of [`crate::heat`], factorised once by
//! faer's sparse Cholesky (single-threaded, `Par::Seq`), solved many times. The elimination
//! order is faer's AMD, or for large views the grid nested dissection that
//! [`LaplaceBeltrami::elimination_order`] carries (then supernodal).

use crate::{LaplaceBeltrami, PvhkError};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::perm::PermRef;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
    factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

/// `A = M + Δt·L` factorised once (sparse Cholesky, single-threaded); the symbolic analysis is
/// kept so that another Δt on the same mesh refactorises numerically only.
pub struct HeatOperator<'a> {
    ops: &'a LaplaceBeltrami,
    upper: SparseColMat<usize, f64>,
    symbolic: SymbolicCholesky<usize>,
    factor: Vec<f64>,
    buffer: MemBuffer,
    dt: f64,
}

impl<'a> HeatOperator<'a> {
    /// Analyses and factorises `M + dt·L`.
    pub fn new(ops: &'a LaplaceBeltrami, dt: f64) -> Result<Self, PvhkError> {
        let upper = upper_heat_matrix(ops, dt)?;
        let n = ops.mass.len();
        let inverse = ops.elimination_order.as_ref().map(|fwd| {
            let mut inv = vec![0; n];
            for (k, &i) in fwd.iter().enumerate() {
                inv[i] = k;
            }
            inv
        });
        // Nested dissection leaves large dense separators at the end of the order: there the
        // supernodal factorisation (dense blocks) is faster, 15 against 41 ms CPU on a
        // 20 567-vertex view (simplicial with AMD), although each solve is ~0.4 ms slower.
        let (ordering, supernodal) = match (&ops.elimination_order, &inverse) {
            (Some(fwd), Some(inv)) => (
                SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n)),
                SupernodalThreshold::FORCE_SUPERNODAL,
            ),
            _ => (SymmetricOrdering::Amd, SupernodalThreshold::AUTO),
        };
        let symbolic = factorize_symbolic_cholesky(
            upper.symbolic(),
            Side::Upper,
            ordering,
            CholeskySymbolicParams {
                supernodal_flop_ratio_threshold: supernodal,
                ..Default::default()
            },
        )
        .map_err(|e| PvhkError::Factorization(format!("{e:?}")))?;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, Par::Seq),
        ]);
        let buffer =
            MemBuffer::try_new(req).map_err(|e| PvhkError::Factorization(format!("{e:?}")))?;
        let factor = vec![0.0; symbolic.len_val()];
        let mut op = Self {
            ops,
            upper,
            symbolic,
            factor,
            buffer,
            dt,
        };
        op.factorize()?;
        Ok(op)
    }

    /// Refactorises for a new `dt`, reusing the symbolic analysis.
    pub fn set_dt(&mut self, dt: f64) -> Result<(), PvhkError> {
        self.upper = upper_heat_matrix(self.ops, dt)?;
        self.dt = dt;
        self.factorize()
    }

    /// The current time step.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    fn factorize(&mut self) -> Result<(), PvhkError> {
        self.symbolic
            .factorize_numeric_llt(
                &mut self.factor,
                self.upper.as_ref(),
                Side::Upper,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut self.buffer),
                Default::default(),
            )
            .map(|_| ())
            .map_err(|e| {
                PvhkError::Factorization(format!("M + Δt·L is not positive definite: {e:?}"))
            })
    }

    /// Solves `A x = rhs` in place (`rhs` must have one entry per vertex).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), PvhkError> {
        let n = rhs.len();
        if n != self.ops.mass.len() {
            return Err(PvhkError::LengthMismatch {
                got: n,
                expected: self.ops.mass.len(),
            });
        }
        LltRef::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            MatMut::from_column_major_slice_mut(rhs, n, 1),
            Par::Seq,
            MemStack::new(&mut self.buffer),
        );
        Ok(())
    }

    /// One implicit Euler step: `u ← A⁻¹ M u`.
    pub fn step(&mut self, u: &mut [f64]) -> Result<(), PvhkError> {
        for (x, m) in u.iter_mut().zip(&self.ops.mass) {
            *x *= m;
        }
        self.solve_in_place(u)
    }

    /// `u` after one step from the unit source at `source` (`M u_0 = e_s`).
    pub fn first_step(&mut self, source: usize) -> Result<Vec<f64>, PvhkError> {
        let n = self.ops.mass.len();
        if source >= n {
            return Err(PvhkError::InvalidConfig(format!(
                "source vertex {source} out of {n}"
            )));
        }
        let mut u = vec![0.0; n];
        u[source] = 1.0;
        self.solve_in_place(&mut u)?;
        Ok(u)
    }
}

/// The upper triangle of `M + dt·L` in compressed columns (rows stay sorted).
fn upper_heat_matrix(
    ops: &LaplaceBeltrami,
    dt: f64,
) -> Result<SparseColMat<usize, f64>, PvhkError> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(PvhkError::InvalidConfig(format!(
            "time step {dt} must be positive"
        )));
    }
    let l = ops.stiffness.as_ref();
    let n = l.ncols();
    let (mut col_ptr, mut row_idx, mut values) =
        (Vec::with_capacity(n + 1), Vec::new(), Vec::new());
    col_ptr.push(0);
    for j in 0..n {
        for (&i, &val) in l.row_idx_of_col_raw(j).iter().zip(l.val_of_col(j)) {
            if i <= j {
                row_idx.push(i);
                values.push(if i == j { ops.mass[i] } else { 0.0 } + dt * val);
            }
        }
        col_ptr.push(row_idx.len());
    }
    Ok(SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        values,
    ))
}
