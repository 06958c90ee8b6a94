//! # motus-signal
//!
//! Signal processing for motion analysis: Butterworth filters with zero-phase filtering that
//! agree with SciPy ([`butterworth`]), EMG processing (band-pass, full-wave rectification,
//! linear envelope, normalization), resampling, gait or propulsion cycles from a force
//! threshold and their time normalization to 0-100 %, OpenSim's coordinate conditioning
//! ([`iir`]) and natural quintic splines for derivatives ([`quintic`]), and comparison statistics (Pearson r
//! with its two-sided p-value, RMS and maximum errors) ([`processing`], [`stats`]).

#![warn(clippy::unwrap_used)]

pub mod butterworth;
pub mod fir;
pub mod iir;
pub mod processing;
pub mod quintic;
pub mod stats;

pub use butterworth::{Band, Filter, FilterError};
pub use fir::{lowpass_fir, opensim_cmc_lowpass};
pub use iir::{lowpass_iir3, opensim_lowpass, pad_and_resample, pad_odd};
pub use processing::{cycles_above, linear_envelope, normalize, rectify, resample_linear, time_normalize, Cycle, CycleMean};
pub use quintic::{QuinticSpline, SplineError};
pub use stats::{max_abs_error, pearson, rms_error, Correlation};
