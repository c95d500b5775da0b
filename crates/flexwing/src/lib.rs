//! # flexwing
//!
//! A flexible wing as a clamped cantilever of Euler–Bernoulli beam elements with a torsional DoF:
//! 3 DoFs per node, stored node by node from the root as `[v, θ, φ]` (see [`assembly::Dof`]):
//!
//! ```text
//! M q̈ + C q̇ + K q = F        (paper eq. 17)
//! ```
//!
//! Sign conventions and units (SI throughout): span coordinate x from the root (m); deflection v
//! positive up (m); slope θ = dv/dx (rad); twist φ positive nose-up (rad); centre-of-gravity
//! offsets positive aft of the elastic axis (m); frequencies ω in rad/s, f in Hz only at the edges.
//! User-facing node numbers are 1-based from the root (node 1 = root), library indices 0-based.
//!
//! The pipeline, one module a stage; each imports only the stages above it in this list
//! (`error`, `limits` and [`grid`], the one range syntax, are shared by all):
//! - [`model`]: case file (TOML) → validated [`model::Model`];
//! - [`element`]: the 6×6 element kernels;
//! - [`assembly`]: DoF map, global M and K in band form, root support, channels;
//! - [`modal`]: natural frequencies, mass-normalised shapes, labels, MAC;
//! - [`damping`]: the damping models as matrices and structured operators (modal damping needs
//!   the modes, so it sits above [`modal`]);
//! - [`statespace`]: (A, B, C, D) with labelled states, inputs and outputs;
//! - [`frequency`]: frequency response H(iω), Bode data;
//! - [`time`]: signals, ZOH/FOH discretization, Newmark;
//! - [`control`]: Lyapunov and Riccati solvers (matrix sign function), LQR/LQE/LQG, balanced
//!   truncation and residualization (issue 14);
//! - [`aero`]: the aerodynamic-operator seam ([`aero::AeroOperator`]; strip theory), p-k and k
//!   flutter, divergence, the aeroservoelastic plant;
//! - [`analysis`]: one call per analysis with typed options and serde-serialisable results
//!   (flutter; modes, state space, frequency response and time simulation of the structure),
//!   what the CLI, the report and the Python package run;
//! - [`sweep`]: many analyses of one case with fields varied;
//! - [`correlation`]: measured (ground-vibration test) modes against the model's: MAC, pairing,
//!   COMAC, eigen-sensitivities and model updating;
//! - [`io`], [`plot`]: writers and figures; they consume result types only;
//! - [`cancel`]: the stop request long loops check (Ctrl-C from Python).
//!
//! # Example
//!
//! The modes and the flutter speed of the Goland wing (strip theory):
//!
//! ```
//! use flexwing::analysis::flutter::{FlutterOptions, flutter};
//! use flexwing::model::Model;
//!
//! let model = Model::load(std::path::Path::new(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../examples/goland_wing.toml"
//! )))?;
//! let options = FlutterOptions { modes: Some(4), ..FlutterOptions::default() };
//! let result = flutter(&model, &options)?;
//! let onset = result.flutter_onset().expect("the Goland wing flutters");
//! assert!((onset.speed_m_s - 137.0).abs() < 1.0, "{}", onset.speed_m_s);
//! # Ok::<(), flexwing::Error>(())
//! ```
//!
//! `crates/flexwing/examples/goland_flutter.rs` builds the same wing in code, without a file.
//!
//! The structural analyses take the channels by name; the frequency response of the built-in
//! paper wing from tip force to tip deflection peaks at its first bending mode:
//!
//! ```
//! use flexwing::analysis::structural::{ChannelOptions, FrfOptions, frf};
//! use flexwing::model::Model;
//!
//! let channels = ChannelOptions { inputs: vec!["tip.v".into()], outputs: vec!["tip.v".into()] };
//! let r = frf(&Model::paper_wing(), &channels, &FrfOptions::default())?;
//! let first_peak = r.frf.peaks(0, 0)[0];
//! let w1 = r.modes.omega_rad_s[0];
//! assert!((first_peak - w1).abs() < 0.01 * w1, "{first_peak} vs {w1}");
//! # Ok::<(), flexwing::Error>(())
//! ```

pub mod aero;
pub mod analysis;
pub mod assembly;
pub mod cancel;
pub mod control;
pub mod correlation;
pub mod damping;
pub mod element;
pub mod error;
pub mod frequency;
pub mod grid;
pub mod io;
pub mod limits;
pub mod modal;
pub mod model;
pub mod plot;
pub mod statespace;
pub mod sweep;
pub mod time;

pub use error::{Error, InputError, Result};
/// The linear-algebra crate of the public matrix types.
pub use faer;
