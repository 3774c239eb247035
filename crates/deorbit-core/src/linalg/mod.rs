//! Dense linear algebra the nalgebra crate does not provide: the matrix exponential and logarithm
//! of a real square matrix and the continuous algebraic Riccati equation (the LQR gain of the
//! drag re-entry guidance tracking, Omar & Bevilacqua 2019 eq 15). Methods and their accuracy are
//! described in docs/models.md (linear algebra).
//!
//! * [`expm`]: scaling and squaring with a diagonal Padé approximant (Higham 2005);
//! * [`real_logm`] (4×4): Schur–Parlett or inverse scaling and squaring;
//! * [`care`], [`lqr`]: stabilising solution of A'X + XA − XBR⁻¹B'X + Q = 0 by the matrix sign
//!   function of the Hamiltonian with Newton refinement; [`lyap`]: A'X + XA + Q = 0.

pub mod care;
pub mod expm;
pub mod logm;

pub use care::{care, care_residual, lqr, lyap, Care};
pub use expm::{expm, expm4};
pub use logm::{eigenvalues, real_logm};

use nalgebra::DMatrix;

/// ‖·‖₁ of a dynamic matrix (largest absolute column sum).
pub(crate) fn norm1(a: &DMatrix<f64>) -> f64 {
    a.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}
