//! Drawings of shrunk cases (SVG, via `render`).

use families::Case;
use instances::problem::ProblemView;
use instances::Engine;
use render::{render_attack_frames_svg, AttackFrames};

/// The attack of the exact engine for attacker `a` of `case`, step by step (see
/// [`render_attack_frames_svg`]); without an attack, the plan alone.
pub fn draw_case(case: &Case, a: usize, exact: Option<&dyn Engine>, engine: &str) -> String {
    let Ok(sc) = case.scenario() else {
        return String::new();
    };
    let attack = exact.and_then(|e| crate::run::first_attack(case, e, a));
    let view = ProblemView::from_scenario(&sc);
    let (s, walk) = attack.unwrap_or((0, vec![case.at(a, 0)]));
    let horizons = view.fixed(s);
    let plan = case.plan();
    let forbidden = case.forbidden();
    let title = format!(
        "{engine}: r{a} certified, exact attack at s = {s}. {}",
        case.summary()
    );
    render_attack_frames_svg(
        &sc.instance,
        &AttackFrames {
            plan: &plan,
            forbidden: &forbidden,
            sensor: case.sensor,
            attacker: a,
            s,
            horizons: &horizons,
            walk: &walk,
            horizon: case.horizon,
            continuation: None,
            title,
        },
    )
}
