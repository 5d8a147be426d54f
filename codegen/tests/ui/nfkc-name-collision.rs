// rustc's own lints on `ﬁ` are not what this test checks: symdyn's error is.
#![allow(uncommon_codepoints, confusable_idents)]
symdyn_codegen::model! {
    model oscillator;
    param fi = 1 [kg];
    param k = 4 [N/m];
    coord x [m];
    param ﬁ = 2 [kg];
    T = 1/2*fi*dot(x)^2;
    V = 1/2*k*ﬁ*x^2;
}

fn main() {}
