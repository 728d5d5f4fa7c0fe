//! Derives a reach spec for each of the six paper robots from its URDF alone and prints the
//! derivation reports (`cargo run -p robots --release --example derive_builtin [-- ID...]`):
//! what a user's own robot goes through, on robots whose hand-written specs are known.

use robots::derive::{DeriveOptions, derive};

fn main() {
    let ids: Vec<String> = std::env::args().skip(1).collect();
    for id in robots::BUILTIN {
        if !ids.is_empty() && !ids.iter().any(|i| i == id) {
            continue;
        }
        let Some((urdf, _)) = robots::builtin_files(id) else {
            continue;
        };
        let start = std::time::Instant::now();
        match derive(urdf, &mut |_| None, &DeriveOptions::default()) {
            Ok(d) => println!(
                "== {id} ({:.0} ms)\n{}",
                start.elapsed().as_secs_f64() * 1e3,
                d.report
            ),
            Err(e) => println!("== {id}: {e}"),
        }
    }
}
