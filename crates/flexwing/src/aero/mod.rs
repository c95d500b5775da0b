//! Aeroelasticity: Theodorsen strip theory on the beam, p-k and k flutter solvers, divergence.
//!
//! Sign conventions (docs/aeroelastic.md): deflection v positive up, twist φ positive nose-up,
//! CG offsets positive aft; damping ratio ζ negative = unstable.

pub mod ase;
pub mod divergence;
pub mod dlm;
pub mod flap;
pub mod flap_dof;
pub mod flutter;
pub mod operator;
pub mod pk;
pub mod rfa;
pub mod rfa_ms;
pub mod strip;
pub mod theodorsen;

pub use ase::{PlantInput, PlantOutput, default_channels, plant, statespace_flutter};
pub use divergence::{Divergence, DivergenceEigen};
pub use flutter::{
    Branch, Finding, FlutterBasis, FlutterPoint, FlutterProblem, FlutterSweep, Method,
    modal_structural_damping,
};
pub use operator::AeroOperator;
pub use strip::AeroModel;
pub use theodorsen::{Theory, theodorsen};
