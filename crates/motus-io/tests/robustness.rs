//! Mutated model files never panic the readers: every mutation either loads or returns an
//! error (a seeded, deterministic mutation sweep; `cargo fuzz` can take over later).

use std::path::Path;

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

const PIECES: [&str; 16] = ["0", "-", "1e308", "nan", "inf", "\"", "[", "]", "=", "\n", "ground", "weld", "custom", ",", "{", "massless = true\n"];

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for _ in 0..1 + rng.below(4) {
        if s.is_empty() {
            break;
        }
        let at = rng.below(s.len());
        match rng.below(3) {
            0 => {
                let end = (at + 1 + rng.below(8)).min(s.len());
                s.drain(at..end);
            }
            1 => {
                let piece = PIECES[rng.below(PIECES.len())];
                for (k, c) in piece.chars().enumerate() {
                    s.insert(at + k, c);
                }
            }
            _ => {
                let other = rng.below(s.len());
                s.swap(at, other);
            }
        }
    }
    s.into_iter().collect()
}

#[test]
fn mutated_toml_models_never_panic() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let seeds = [
        motus_io::model_toml::to_string(&motus_core::models::arm2()),
        std::fs::read_to_string(root.join("tests/models/tree30.toml")).unwrap(),
        include_str!("../../../tests/models/custom_knee.toml").to_string(),
    ];
    let mut rng = Rng(0x9E3779B97F4A7C15);
    let (mut ok, mut rejected) = (0, 0);
    for seed in &seeds {
        for _ in 0..700 {
            let text = mutate(seed, &mut rng);
            let result = std::panic::catch_unwind(|| motus_io::model_toml::read_str(&text, Path::new("m.toml")));
            match result {
                Ok(Ok(_)) => ok += 1,
                Ok(Err(e)) => {
                    assert!(e.to_string().starts_with("m.toml"), "errors name the file: {e}");
                    rejected += 1
                }
                Err(_) => panic!("the TOML reader panicked on:\n{text}"),
            }
        }
    }
    assert!(rejected > 100 && ok > 10, "the sweep must exercise both outcomes ({ok} loaded, {rejected} rejected)");
}

#[test]
fn mutated_urdf_never_panics() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let seed = std::fs::read_to_string(root.join("tests/models/arm7.urdf")).unwrap();
    let mut rng = Rng(12345);
    for _ in 0..500 {
        let text = mutate(&seed, &mut rng);
        let result = std::panic::catch_unwind(|| motus_io::urdf::read_str(&text, Path::new("m.urdf")));
        assert!(result.is_ok(), "the URDF reader panicked on:\n{text}");
    }
}
