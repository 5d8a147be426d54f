//! Compile-fail tests: bad models become `compile_error!` at the offending token.
//! Regenerate the `.stderr` files with `TRYBUILD=overwrite cargo test -p symdyn-codegen`
//! and read them before committing.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
