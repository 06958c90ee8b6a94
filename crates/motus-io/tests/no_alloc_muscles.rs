//! Muscle geometry allocates nothing once its workspace has seen a pose: lengths, speeds and
//! moment arms of every Rajagopal2016 muscle (80, with cylinder wrapping) under a counting
//! global allocator.
#![allow(unsafe_code)]

use motus_muscle::MomentArms;
use std::path::PathBuf;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(|a| a.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(|a| a.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn count<R>(f: impl FnOnce() -> R) -> usize {
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    std::hint::black_box(r);
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn muscle_geometry_does_not_allocate_after_warm_up() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/models/opensim/Rajagopal2016.osim");
    let system = motus_io::osim::read_file(&path).unwrap().system;
    let model = &system.model;
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden/opensim_rajagopal2016.json")).unwrap(),
    )
    .unwrap();
    let poses: Vec<Vec<f64>> = golden["poses"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let mut q = model.default_q();
            for (c, x) in p["q"].as_object().unwrap() {
                q[model.q_index(c).unwrap()] = x.as_f64().unwrap();
            }
            q
        })
        .collect();
    let v = vec![0.5; model.nv];
    let mut ws = MomentArms::new(&system);
    let mut out = vec![0.0; system.muscles.len()];
    let mut arms = nalgebra::DMatrix::zeros(system.muscles.len(), model.nv);
    for q in &poses {
        ws.lengths(&system, q, &mut out).unwrap();
        ws.moment_arms(&system, q, &mut arms).unwrap();
    }
    for q in &poses {
        assert_eq!(count(|| ws.lengths(&system, q, &mut out).unwrap()), 0, "lengths");
        assert_eq!(count(|| ws.speeds(&system, q, &v, &mut out).unwrap()), 0, "speeds");
        assert_eq!(count(|| ws.moment_arms(&system, q, &mut arms).unwrap()), 0, "moment arms");
    }
}
