//! Element kernels: numbers in, small fixed-size matrices out. No knowledge of the mesh.
//!
//! Local DoF order of the 6-DoF beam–torsion element (paper Fig. 4):
//! `[v₁, θ₁, φ₁, v₂, θ₂, φ₂]`, with v the deflection (m, positive up), θ = dv/dx the slope (rad)
//! and φ the twist about the elastic axis (rad, positive nose-up).

pub mod beam_torsion;

/// A 6×6 element matrix in the local DoF order above.
pub type Mat6 = [[f64; 6]; 6];

pub use beam_torsion::{hermite, mass, stiffness};
