//! Modal analysis of the paper wing's section at several mesh sizes. Run:
//! `cargo bench -p flexwing --bench modal`.
//! - `modes_all`: assembly + the dense flexibility-reduced eigen solve, all modes;
//! - `lowest_20`: assembly + shift-invert Lanczos (statics operator), the lowest 20 modes —
//!   the scaling table of docs/performance.md (10⁶ elements is run from the CLI there);
//! - `lowest_20_factored`: the same with a sparse Cholesky of K as the operator;
//! - `assemble_only`: band assembly.

use flexwing::assembly::assemble;
use flexwing::modal::{self, InverseOperator, ModalOptions, Solver};
use flexwing::model::{Model, paper_wing_case};

fn main() {
    divan::main();
}

fn wing(elements: i64) -> Model {
    let mut case = paper_wing_case();
    case.segments[0].elements = elements;
    Model::from_case(&case).unwrap()
}

fn lanczos(inverse: InverseOperator) -> ModalOptions {
    ModalOptions {
        solver: Solver::Lanczos,
        inverse,
        ..Default::default()
    }
}

#[divan::bench(args = [4, 100, 1000], sample_count = 5, sample_size = 1)]
fn modes_all(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    bencher.bench(|| modal::solve(&assemble(&model), None).unwrap());
}

#[divan::bench(args = [1_000, 10_000, 100_000], sample_count = 3, sample_size = 1)]
fn lowest_20(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    let opts = lanczos(InverseOperator::Statics);
    bencher.bench(|| modal::solve_with(&assemble(&model), Some(20), &opts).unwrap());
}

#[divan::bench(args = [1_000, 10_000], sample_count = 3, sample_size = 1)]
fn lowest_20_factored(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    let opts = lanczos(InverseOperator::Factorization);
    bencher.bench(|| modal::solve_with(&assemble(&model), Some(20), &opts).unwrap());
}

#[divan::bench(args = [4, 100, 1000, 100_000], sample_count = 5, sample_size = 1)]
fn assemble_only(bencher: divan::Bencher, elements: i64) {
    let model = wing(elements);
    bencher.bench(|| assemble(&model));
}
