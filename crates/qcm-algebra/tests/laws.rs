//! Laws of the qualitative algebra: exact results where the algebra is exact, every sign set
//! (the empty one included) run through every operation, soundness against numbers, and truth
//! tables of one to four parents.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use qcm_algebra::{
    Condition, Domain, Interval, OperatingRegion, Sign, SignSet, TruthTable, check_partition,
};

use Sign::{Minus, Plus, Zero};

fn sign() -> impl Strategy<Value = Sign> {
    prop::sample::select(Sign::ALL.to_vec())
}

/// Numbers with zero drawn often, so the ZERO sign is exercised.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e6f64..1e6, -1.0f64..1.0]
}

fn sign_set() -> impl Strategy<Value = SignSet> {
    prop::collection::vec(sign(), 1..=3).prop_map(|v| v.into_iter().collect())
}

/// All eight sets of signs, the empty one first, each built from its members.
fn all_sign_sets() -> Vec<SignSet> {
    (0..8u8)
        .map(|bits| {
            Sign::ALL
                .into_iter()
                .enumerate()
                .filter(|(i, _)| bits & (1 << i) != 0)
                .map(|(_, s)| s)
                .collect()
        })
        .collect()
}

fn set(signs: &[Sign]) -> SignSet {
    signs.iter().copied().collect()
}

#[test]
fn addition_of_signs_is_exact_where_the_signs_agree() {
    let any = SignSet::ANY;
    let expected = [
        (Minus, Minus, set(&[Minus])),
        (Minus, Zero, set(&[Minus])),
        (Minus, Plus, any),
        (Zero, Minus, set(&[Minus])),
        (Zero, Zero, set(&[Zero])),
        (Zero, Plus, set(&[Plus])),
        (Plus, Minus, any),
        (Plus, Zero, set(&[Plus])),
        (Plus, Plus, set(&[Plus])),
    ];
    for (a, b, sum) in expected {
        assert_eq!(a + b, sum, "{a} plus {b}");
    }
}

#[test]
fn product_and_negation_of_signs_are_exact() {
    let expected = [
        (Minus, Minus, Plus),
        (Minus, Zero, Zero),
        (Minus, Plus, Minus),
        (Zero, Minus, Zero),
        (Zero, Zero, Zero),
        (Zero, Plus, Zero),
        (Plus, Minus, Minus),
        (Plus, Zero, Zero),
        (Plus, Plus, Plus),
    ];
    for (a, b, product) in expected {
        assert_eq!(a * b, product, "{a} times {b}");
    }
    assert_eq!([-Minus, -Zero, -Plus], [Plus, Zero, Minus]);
}

#[test]
fn every_sign_set_through_every_operation() {
    let sets = all_sign_sets();
    assert_eq!(sets.len(), 8);
    assert_eq!(sets[0], SignSet::EMPTY);
    assert_eq!(sets[7], SignSet::ANY);
    for &a in &sets {
        // A set is the union of its members; negation flips each member.
        assert_eq!(a.iter().count(), a.len());
        assert_eq!(a.is_empty(), a.iter().next().is_none());
        assert_eq!(-a, a.iter().map(|s| -s).collect::<SignSet>());
        assert_eq!(-(-a), a);
        assert_eq!(a.single().is_some(), a.len() == 1);
        let text = a.to_string();
        if a.is_empty() {
            assert_eq!(text, "{}");
            assert!(text.parse::<SignSet>().is_err());
        } else {
            assert_eq!(text.parse::<SignSet>().unwrap(), a, "{text}");
        }
        for &b in &sets {
            // The set operations are the pointwise ones, exactly.
            let mut sum = SignSet::EMPTY;
            let mut product = SignSet::EMPTY;
            for x in a.iter() {
                for y in b.iter() {
                    sum = sum.union(x + y);
                    product = product.with(x * y);
                }
            }
            assert_eq!(a + b, sum, "{a} plus {b}");
            assert_eq!(a * b, product, "{a} times {b}");
            assert_eq!(a + b, b + a);
            assert_eq!(a * b, b * a);
            assert_eq!(a.union(b), a.iter().chain(b.iter()).collect::<SignSet>());
            assert_eq!(
                a.intersection(b),
                a.iter().filter(|s| b.contains(*s)).collect::<SignSet>()
            );
            for &c in &sets {
                assert_eq!((a + b) + c, a + (b + c));
                assert_eq!((a * b) * c, a * (b * c));
                // a*(b+c) may be less precise than a*b + a*c, never wrong.
                let (left, right) = (a * (b + c), a * b + a * c);
                assert_eq!(left.union(right), right, "{a} * ({b} + {c})");
            }
        }
        // Identities, and the empty set absorbs.
        assert_eq!(a + set(&[Zero]), a);
        assert_eq!(a * set(&[Plus]), a);
        assert_eq!(a + SignSet::EMPTY, SignSet::EMPTY);
        assert_eq!(a * SignSet::EMPTY, SignSet::EMPTY);
    }
    // Exact where the signs agree, on sets too.
    assert_eq!(set(&[Zero, Plus]) + set(&[Plus]), set(&[Plus]));
    assert_eq!(set(&[Zero, Plus]) + set(&[Zero, Plus]), set(&[Zero, Plus]));
    assert_eq!(set(&[Minus, Plus]) * set(&[Minus]), set(&[Minus, Plus]));
    assert_eq!(set(&[Zero, Plus]) * set(&[Minus]), set(&[Minus, Zero]));
}

/// Every tuple of `n` signs in lexicographic order (`-` before `0` before `+`), built without
/// the library's own numbering.
fn tuples(n: usize) -> Vec<Vec<Sign>> {
    (0..n).fold(vec![Vec::new()], |acc, _| {
        acc.iter()
            .flat_map(|t| {
                Sign::ALL.into_iter().map(move |s| {
                    let mut t = t.clone();
                    t.push(s);
                    t
                })
            })
            .collect()
    })
}

proptest! {
    #[test]
    fn sign_of_a_product_is_the_product_of_signs(a in number(), b in number()) {
        prop_assert_eq!(Sign::of(a * b), Sign::of(a) * Sign::of(b));
    }

    #[test]
    fn qualitative_addition_is_sound(a in number(), b in number()) {
        prop_assert!((Sign::of(a) + Sign::of(b)).contains(Sign::of(a + b)));
    }

    #[test]
    fn negation_is_an_involution_and_flips_the_number(a in number()) {
        prop_assert_eq!(-(-Sign::of(a)), Sign::of(a));
        prop_assert_eq!(-Sign::of(a), Sign::of(-a));
    }

    #[test]
    fn deadband_sign_agrees_with_the_number_outside_the_band(x in -10.0f64..10.0, band in 0.0f64..1.0) {
        let s = Sign::of_with_deadband(x, band);
        if x.abs() > band { prop_assert_eq!(s, Sign::of(x)); } else { prop_assert_eq!(s, Sign::Zero); }
    }

    #[test]
    fn tables_of_one_to_four_parents_answer_by_their_rows(
        (n_parents, outputs) in (1usize..=4).prop_flat_map(|n| {
            (Just(n), prop::collection::vec(prop::option::of(sign_set()), 3usize.pow(n as u32)))
        }),
        desired in sign(),
    ) {
        let rows = tuples(n_parents);
        let mut table = TruthTable::new(n_parents).unwrap();
        for (row, out) in rows.iter().zip(&outputs) {
            if let Some(out) = out {
                table.set(row, *out).unwrap();
            }
        }
        prop_assert_eq!(table.n_parents(), n_parents);
        for (row, out) in rows.iter().zip(&outputs) {
            prop_assert_eq!(table.eval(row), *out);
        }
        // The inverse and `possible` list exactly the rows, in lexicographic order.
        let exact: Vec<Vec<Sign>> = rows.iter().zip(&outputs)
            .filter(|(_, out)| **out == Some(SignSet::from(desired)))
            .map(|(row, _)| row.clone())
            .collect();
        let may: Vec<Vec<Sign>> = rows.iter().zip(&outputs)
            .filter(|(_, out)| out.is_some_and(|o| o.contains(desired)))
            .map(|(row, _)| row.clone())
            .collect();
        prop_assert_eq!(table.inverse(desired), exact.clone());
        prop_assert_eq!(table.possible(desired), may);
        prop_assert_eq!(table.can_yield(desired), !exact.is_empty());
        let missing: Vec<Vec<Sign>> = rows.iter().zip(&outputs)
            .filter(|(_, out)| out.is_none())
            .map(|(row, _)| row.clone())
            .collect();
        prop_assert_eq!(table.is_complete(), missing.is_empty());
        prop_assert_eq!(table.missing(), missing);
        let known: Vec<(Vec<Sign>, SignSet)> = rows.iter().zip(&outputs)
            .filter_map(|(row, out)| out.map(|o| (row.clone(), o)))
            .collect();
        prop_assert_eq!(table.rows().collect::<Vec<_>>(), known);
        // A row of the wrong length is neither read nor written.
        let short = &rows[0][1..];
        prop_assert_eq!(table.eval(short), None);
        prop_assert!(table.set(short, SignSet::ANY).is_err());
    }

    #[test]
    fn regions_cut_at_sorted_landmarks_form_a_partition(mut marks in prop::collection::vec(-179.0f64..179.0, 0..6)) {
        marks.sort_by(f64::total_cmp);
        marks.dedup();
        let mut bounds = vec![-180.0];
        bounds.extend(marks);
        bounds.push(180.0);
        let regions: Vec<OperatingRegion<&str>> = bounds.windows(2).map(|w| OperatingRegion {
            conditions: vec![("x", Condition::InRange(Interval::new(w[0], w[1]).unwrap()))],
        }).collect();
        let domain = |_: &&str| Domain::Continuous(Interval::new(-180.0, 180.0).unwrap());
        prop_assert!(check_partition(&regions, domain).is_empty());
        if regions.len() > 1 {
            prop_assert_eq!(check_partition(&regions[1..], domain).len(), 1);
        }
    }
}
