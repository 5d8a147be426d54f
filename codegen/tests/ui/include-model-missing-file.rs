symdyn_codegen::include_model!("tests/ui/models/no-such-model.sdm");

fn main() {}
