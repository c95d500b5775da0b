//! Modal analysis (assembly + dense K-reduced eigen solve, all modes) for 4, 100 and 1000
//! elements of the paper wing's section. Run: `cargo bench -p flexwing --bench modal`.

use flexwing::assembly::assemble;
use flexwing::modal;
use flexwing::model::{Model, paper_wing_case};

fn main() {
    divan::main();
}

fn wing(elements: i64) -> Model {
    let mut case = paper_wing_case();
    case.segments[0].elements = elements;
    Model::from_case(&case).unwrap()
}

#[divan::bench(args = [4, 100, 1000], sample_count = 5, sample_size = 1)]
fn modes_all(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    bencher.bench(|| modal::solve(&assemble(&model), None).unwrap());
}

#[divan::bench(args = [4, 100, 1000], sample_count = 5, sample_size = 1)]
fn assemble_only(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    bencher.bench(|| assemble(&model));
}
