//! The construction order: valid, deterministic, independent of declaration order.

mod common;

use faultline::check;
use proptest::prelude::*;

fn paper() -> String {
    std::fs::read_to_string(common::example("paper-network.fault")).expect("paper network")
}

fn order_names(source: &str) -> Vec<String> {
    let (checked, diags) = faultline::check(source);
    let checked = checked.unwrap_or_else(|| panic!("{diags:#?}"));
    let model = checked.model();
    checked
        .plan
        .order
        .iter()
        .map(|&f| model.fault(f).name.clone())
        .collect()
}

#[test]
fn the_paper_network_orders_as_the_paper() {
    assert_eq!(
        order_names(&paper()),
        ["f304", "f45", "f48", "f31", "f49", "f33", "f47"]
    );
}

#[test]
fn every_relation_goes_from_older_to_later_in_the_order() {
    let (checked, _) = faultline::check(&paper());
    let checked = checked.expect("paper network checks");
    let pos: Vec<usize> = {
        let mut p = vec![0; checked.plan.order.len()];
        for (k, f) in checked.plan.order.iter().enumerate() {
            p[f.index()] = k;
        }
        p
    };
    let model = checked.model();
    assert_eq!(model.relations.len(), 13);
    for r in &model.relations {
        assert!(pos[r.older.index()] < pos[r.younger.index()]);
    }
}

#[test]
fn order_dot_is_a_snapshot() {
    let (checked, _) = faultline::check(&paper());
    let dot = check::to_dot(checked.expect("checks").model());
    common::snapshots("order", || {
        insta::assert_snapshot!("paper-network.dot", dot)
    });
}

/// The source text of each top-level item, in declaration order.
fn item_texts(source: &str) -> Vec<String> {
    let file = faultline::syntax::parse(source).expect("parses");
    file.items
        .iter()
        .map(|i| source[i.span().start..i.span().end].to_owned())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn order_and_model_do_not_depend_on_declaration_order(
        items in Just(item_texts(&paper())).prop_shuffle()
    ) {
        let shuffled = items.join("\n\n");
        let (a, _) = faultline::check(&paper());
        let (b, _) = faultline::check(&shuffled);
        let (a, b) = (a.expect("original checks"), b.expect("shuffled checks"));
        prop_assert_eq!(&a.plan, &b.plan);
        prop_assert_eq!(a.model(), b.model());
    }
}
