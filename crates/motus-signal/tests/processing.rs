//! Cycle detection, time normalization, resampling, envelopes and filter errors, against
//! closed-form expectations.

use motus_signal::{cycles_above, linear_envelope, rectify, resample_linear, rms_error, time_normalize, Band, Cycle, Filter, FilterError};

#[test]
fn cycles_are_the_runs_above_threshold() {
    let f = [0.0, 2.0, 3.0, 0.5, 0.0, 5.0, 5.0, 5.0, 0.2, 4.0];
    assert_eq!(cycles_above(&f, 1.0, 2), vec![Cycle { start: 1, end: 3 }, Cycle { start: 5, end: 8 }]);
    assert_eq!(cycles_above(&f, 1.0, 1).last(), Some(&Cycle { start: 9, end: 10 }), "a run at the end counts");
    assert!(cycles_above(&f, 10.0, 1).is_empty());
}

#[test]
fn time_normalization_maps_each_cycle_to_0_100_percent() {
    let fs = 100.0;
    let t: Vec<f64> = (0..300).map(|k| k as f64 / fs).collect();
    // two ramps of different durations: both normalize to the same 0→1 line
    let mut y = vec![0.0; 300];
    for k in 10..60 {
        y[k] = (k - 10) as f64 / 49.0;
    }
    for k in 100..230 {
        y[k] = (k - 100) as f64 / 129.0;
    }
    let cycles = [Cycle { start: 10, end: 60 }, Cycle { start: 100, end: 230 }];
    let m = time_normalize(&t, &y, &cycles, 101);
    assert_eq!(m.percent.len(), 101);
    for k in 0..101 {
        assert!((m.mean[k] - k as f64 / 100.0).abs() < 1e-12, "{k}: {}", m.mean[k]);
        assert!(m.std[k] < 1e-12);
    }
}

#[test]
fn resampling_interpolates_and_holds_ends() {
    let t = [0.0, 1.0, 3.0];
    let y = [0.0, 2.0, 6.0];
    assert_eq!(resample_linear(&t, &y, &[-1.0, 0.5, 2.0, 5.0]), vec![0.0, 1.0, 4.0, 6.0]);
}

#[test]
fn envelope_follows_the_amplitude_of_a_modulated_burst() {
    let fs = 1000.0;
    let n = 3000;
    let mut state = 12345u64;
    let mut noise = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let amplitude: Vec<f64> = (0..n).map(|k| 1.0 + (2.0 * std::f64::consts::PI * 1.0 * k as f64 / fs).sin()).collect();
    let raw: Vec<f64> = amplitude.iter().map(|a| a * noise() + 0.3).collect();
    let env = linear_envelope(&raw, fs, (20.0, 450.0), 6.0).unwrap();
    // uniform noise has mean |x| of 1/2; after band-passing a little less: compare shapes
    let scale = env.iter().sum::<f64>() / amplitude.iter().sum::<f64>();
    let fitted: Vec<f64> = amplitude.iter().map(|a| a * scale).collect();
    let err = rms_error(&env[300..n - 300], &fitted[300..n - 300]) / scale;
    assert!(err < 0.15, "envelope tracks the 1 Hz modulation: relative RMS {err}");
    assert!(rectify(&[1.0, -1.0, 3.0]).iter().all(|v| *v >= 0.0));
}

#[test]
fn bad_filters_and_signals_are_errors() {
    assert_eq!(Filter::butterworth(0, Band::LowPass(6.0), 100.0), Err(FilterError::Order(0)));
    assert!(matches!(Filter::butterworth(4, Band::LowPass(60.0), 100.0), Err(FilterError::Cutoff { .. })));
    assert!(matches!(Filter::butterworth(2, Band::BandPass(40.0, 20.0), 100.0), Err(FilterError::Cutoff { .. })));
    let f = Filter::butterworth(4, Band::LowPass(6.0), 100.0).unwrap();
    assert!(matches!(f.filtfilt(&[1.0; 10]), Err(FilterError::TooShort { .. })));
    let mut x = vec![1.0; 100];
    x[7] = f64::NAN;
    assert_eq!(f.filtfilt(&x), Err(FilterError::NotFinite(7)));
    let y = f.filtfilt(&vec![2.5; 100]).unwrap();
    assert!(y.iter().all(|v| (v - 2.5).abs() < 1e-12), "a constant passes unchanged");
}
