//! Unit tests of the two feature layouts.

use super::*;

fn example() -> Vec<f64> {
    // 3 states x 4 features; state 1 has no non-zero.
    vec![1.0, 0.0, 0.0, 2.5, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0, 3.0, 0.0]
}

#[test]
fn both_layouts_agree_on_every_operation() {
    let dense = FeatureMatrix::dense(3, 4, example()).unwrap();
    let mut rows = FeatureRows::new(4);
    for r in example().chunks(4) {
        rows.push_dense(r);
    }
    let sparse = rows.finish(FeatureLayout::Sparse).unwrap();
    assert_eq!(sparse.layout(), FeatureLayout::Sparse);
    assert_eq!(sparse.nnz(), 4);
    let theta = [0.5, -2.0, 4.0, 1.0];
    assert_eq!(dense.reward(&theta), sparse.reward(&theta));
    assert_eq!(sparse.reward(&theta), vec![3.0, 0.0, 14.0]);
    assert_eq!(dense.to_dense(), sparse.to_dense());
    for s in 0..3 {
        let (mut a, mut b) = (vec![1.0; 4], vec![1.0; 4]);
        dense.add_row_scaled(s, 2.0, &mut a);
        sparse.add_row_scaled(s, 2.0, &mut b);
        assert_eq!(a, b);
        for f in 0..4 {
            assert_eq!(dense.get(s, f), sparse.get(s, f));
        }
        let (mut a, mut b) = (vec![9.0; 2], vec![9.0; 2]);
        dense.row(s).write_range(2, &mut a);
        sparse.row(s).write_range(2, &mut b);
        assert_eq!(a, b);
    }
    assert_eq!(
        dense.select_rows(&[2, 0]).to_dense(),
        sparse.select_rows(&[2, 0]).to_dense()
    );
}

#[test]
fn the_automatic_choice_needs_many_columns_and_mostly_zeros() {
    assert!(!prefers_sparse(1000, 4, 0));
    assert!(prefers_sparse(1000, 100, 1000));
    assert!(!prefers_sparse(1000, 100, 50_000));
    let onehot: Vec<f64> = (0..20 * 20).map(|i| f64::from(i % 21 == 0)).collect();
    let m = FeatureMatrix::dense_auto(20, 20, onehot).unwrap();
    assert_eq!(m.layout(), FeatureLayout::Sparse);
}

#[test]
fn bad_sparse_input_is_an_error() {
    assert!(FeatureMatrix::sparse(2, 3, vec![0, 1], vec![0], vec![1.0]).is_err());
    assert!(FeatureMatrix::sparse(1, 3, vec![0, 2], vec![2, 1], vec![1.0, 1.0]).is_err());
    assert!(FeatureMatrix::sparse(1, 3, vec![0, 1], vec![3], vec![1.0]).is_err());
    assert!(FeatureMatrix::sparse(1, 3, vec![0, 1], vec![0], vec![f64::NAN]).is_err());
    assert!(FeatureMatrix::dense(1, 2, vec![0.0, f64::INFINITY]).is_err());
}
