//! The short soak (CI): every robot × E1/E2/E3 × paper/safe configuration with random and
//! adversarial actions and setters, invariants checked after every call. `cargo xtask soak` runs
//! the long one.

use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn a_short_soak_breaks_no_invariant() {
    // 10^5 steps natively, a tenth in wasm (the same code).
    let each = if cfg!(target_arch = "wasm32") {
        300
    } else {
        2_800
    };
    let mut steps = 0;
    for (name, r) in reachlab_tests::soak::soak_all(each, 7).expect("envs") {
        assert_eq!(r.violations, 0, "{name}: {:#?}", r.messages);
        assert!(
            r.refused_actions > 0 && r.setter_calls > 0 && r.resets > 1,
            "{name}: {r:?}"
        );
        steps += r.steps;
    }
    assert!(steps >= 36 * each);
}
