symdyn_codegen::model! {
    model oscillator;
    param m = 1 [kg];
    param k = 4 [N/m];
    #[allow(unsued)]
    param h = 1 [m];
    coord x [m];
    T = 1/2*m*dot(x)^2;
    V = 1/2*k*x^2;
}

fn main() {}
