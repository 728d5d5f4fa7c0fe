//! The short fuzz (CI): seeded structure-aware mutants of the real files and the bad-input
//! corpora through every loader; none may panic. `cargo xtask fuzz` runs the long one.

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn mutants_of_every_input_give_a_value_or_a_typed_error() {
    let native = !cfg!(target_arch = "wasm32");
    // Quiet panics: a finding is reported by its input, not by the hook's output.
    #[cfg(not(target_arch = "wasm32"))]
    std::panic::set_hook(Box::new(|_| {}));
    for target in reachlab_tests::fuzz::targets() {
        assert!(!target.seeds.is_empty(), "{}: no seeds", target.name);
        let n = match (target.name, native) {
            ("policy.json + weights", true) => 300,
            ("URDF derivation", true) => 100,
            ("URDF derivation", false) => 10,
            ("env description + steps", true) => 600,
            (_, true) => 3_000,
            ("policy.json + weights", false) => 30,
            (_, false) => 200,
        };
        let r = reachlab_tests::fuzz::fuzz(&target, n, 11, None);
        let _ = std::panic::take_hook();
        assert!(
            r.crashes.is_empty(),
            "{}: {} of {} inputs panicked; the first: {:?}",
            target.name,
            r.crashes.len(),
            r.executions,
            String::from_utf8_lossy(&r.crashes[0][..r.crashes[0].len().min(400)])
        );
        #[cfg(not(target_arch = "wasm32"))]
        std::panic::set_hook(Box::new(|_| {}));
    }
    let _ = std::panic::take_hook();
}

/// The long fuzz's findings (`tests/fuzz_regressions/`, its README says what each was), each
/// replayed through the target it was found on: no panic, and the verdict it must now get
/// (`false`: refused with a typed error).
#[wasm_bindgen_test(unsupported = test)]
fn every_regression_input_gets_its_verdict() {
    let regressions: [(&str, &[u8], bool); 1] = [(
        "policy.json + weights",
        include_bytes!("../fuzz_regressions/policy_json___weights-inserted_bytes.bin"),
        false,
    )];
    let targets = reachlab_tests::fuzz::targets();
    for (name, input, accepted) in regressions {
        let target = targets
            .iter()
            .find(|t| t.name == name)
            .unwrap_or_else(|| panic!("no fuzz target `{name}`"));
        assert_eq!(
            (target.run)(input),
            accepted,
            "{name}: {} bytes",
            input.len()
        );
    }
}
