//! Where a run's phases end and where the human stepped in, from its `events.jsonl`: one maze panel
//! per stretch of env steps with the end states of every non-forward phase (coloured by why it
//! ended: LNT's `returned` and `reset_retry`, R3L's `t_perturb`, ...), the manual resets (trap falls
//! apart from an algorithm's own rule) and the aborts. For any agent, probe or not: this is the
//! picture of *where* a reset policy gets stuck.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;
use rsa_core::scene::TopDownLayout;
use rsa_core::trainer::is_irreversible_cause;
use serde_json::Value;

use super::{PANEL_PIXELS_PER_METRE, VizError};
use crate::plot::ensure_font;
use crate::render::{Layer, LayoutCanvas, Rgb, draw_layer, draw_layout};

/// Height of the title strip above each panel, pixels (three lines).
const TITLE: u32 = 58;
/// Colours of the phase-end reasons with the names the titles give them, in sorted reason order
/// (cycled beyond).
const REASON_COLOURS: [(Rgb, &str); 4] =
    [(Rgb::GREEN, "green"), (Rgb::BLUE, "blue"), (Rgb(23, 190, 207), "cyan"), (Rgb(140, 86, 75), "brown")];
/// Manual resets by the supervisor's irreversibility rule (trap falls).
const TRAP_FALL: Rgb = Rgb::RED;
/// Manual resets an algorithm asked for by its own rule, and physics blow-ups.
const OWN_RULE: Rgb = Rgb::ORANGE;
/// Aborts of the forward phase.
const ABORT: Rgb = Rgb(148, 103, 189);

/// The `(x, y)` points of one stretch `[from, to]` of env steps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PhaseEndWindow {
    /// First env step of the stretch.
    pub from: u64,
    /// Last env step of the stretch.
    pub to: u64,
    /// Where a non-forward phase (reset, perturb) ended, by the reason it ended (`returned`, ...).
    pub phase_ends: BTreeMap<String, Vec<[f32; 2]>>,
    /// Manual resets because the agent was in an irreversible state.
    pub trap_falls: Vec<[f32; 2]>,
    /// Manual resets by an algorithm's own rule (or after a physics blow-up).
    pub own_rule: Vec<[f32; 2]>,
    /// Aborts of the forward phase.
    pub aborts: Vec<[f32; 2]>,
}

fn xy(v: &Value) -> Option<[f32; 2]> {
    let s = v.get("state")?.as_array()?;
    Some([s.first()?.as_f64()? as f32, s.get(1)?.as_f64()? as f32])
}

/// The events of `run_dir/events.jsonl` split into `windows` equal stretches of `steps` env steps.
/// Phase switches logged before their state was recorded carry no point and are left out; torn
/// lines are skipped.
pub fn read_phase_ends(run_dir: &Path, steps: u64, windows: usize) -> Result<Vec<PhaseEndWindow>, VizError> {
    let p = run_dir.join("events.jsonl");
    let text = std::fs::read_to_string(&p).map_err(|e| VizError::io(&p, e))?;
    let windows = windows.max(1) as u64;
    let width = steps.max(1).div_ceil(windows);
    let mut out: Vec<PhaseEndWindow> = (0..windows)
        .map(|i| PhaseEndWindow {
            from: i * width + 1,
            to: ((i + 1) * width).min(steps.max(1)),
            ..Default::default()
        })
        .collect();
    for v in text.lines().filter_map(|l| serde_json::from_str::<Value>(l).ok()) {
        let (Some(step), Some(event), Some(point)) =
            (v.get("step").and_then(Value::as_u64), v.get("event").and_then(Value::as_str), xy(&v))
        else {
            continue;
        };
        let i = (step.saturating_sub(1) / width).min(windows - 1) as usize;
        let w = &mut out[i];
        match event {
            "phase_switch" if v.get("from").and_then(Value::as_str) != Some("forward") => {
                let reason = v.get("reason").and_then(Value::as_str).unwrap_or("?").to_string();
                w.phase_ends.entry(reason).or_default().push(point);
            }
            "manual_reset" if v.get("cause").and_then(Value::as_str).is_some_and(is_irreversible_cause) => {
                w.trap_falls.push(point)
            }
            "manual_reset" => w.own_rule.push(point),
            "abort" => w.aborts.push(point),
            _ => {}
        }
    }
    Ok(out)
}

fn reason_colours(windows: &[PhaseEndWindow]) -> BTreeMap<String, (Rgb, &'static str)> {
    let mut reasons: Vec<&String> = windows.iter().flat_map(|w| w.phase_ends.keys()).collect();
    reasons.sort();
    reasons.dedup();
    reasons
        .into_iter()
        .enumerate()
        .map(|(i, r)| (r.clone(), REASON_COLOURS[i % REASON_COLOURS.len()]))
        .collect()
}

/// Draws one panel per window into `path` (PNG): phase ends as small discs coloured by reason,
/// trap falls red, own-rule resets orange, aborts purple; the true pits outlined.
pub fn draw_phase_ends(
    layout: &TopDownLayout,
    windows: &[PhaseEndWindow],
    path: &Path,
) -> Result<(), VizError> {
    ensure_font().map_err(VizError::Font)?;
    if windows.is_empty() {
        return Err(VizError::Unsupported("nothing to draw: no stretch of env steps".into()));
    }
    let canvas = LayoutCanvas::new(layout, PANEL_PIXELS_PER_METRE)?;
    let (pw, ph) = canvas.size();
    let name = path.display().to_string();
    let err = |e: &dyn std::fmt::Debug| crate::render::RenderError::Draw {
        path: name.clone(),
        detail: format!("{e:?}"),
    };
    let root = BitMapBackend::new(path, (pw * windows.len() as u32, ph + TITLE)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let font = ("sans-serif", 14).into_font();
    let colours = reason_colours(windows);
    let pits: Vec<[f32; 4]> = layout.pits.iter().map(|p| [p.x0, p.y0, p.x1, p.y1]).collect();
    for (c, w) in windows.iter().enumerate() {
        let x = c as i32 * pw as i32;
        let ends = w
            .phase_ends
            .iter()
            .map(|(r, pts)| format!("{} {r} {}", colours[r].1, pts.len()))
            .collect::<Vec<_>>()
            .join(", ");
        let lines = [
            format!("steps {}-{}: phase ends (non-forward)", w.from, w.to),
            if ends.is_empty() { "none".to_string() } else { ends },
            format!(
                "red trap falls {}, orange own rule {}, purple aborts {}",
                w.trap_falls.len(),
                w.own_rule.len(),
                w.aborts.len()
            ),
        ];
        for (i, l) in lines.into_iter().enumerate() {
            root.draw(&Text::new(l, (x + 6, 3 + 18 * i as i32), font.clone())).map_err(|e| err(&e))?;
        }
        let panel = root.clone().shrink((x, TITLE as i32), (pw, ph));
        draw_layout(&panel, &canvas, layout, &name)?;
        let mut layers = vec![];
        if !pits.is_empty() {
            layers.push(Layer::Boxes { rects: pits.clone(), color: Rgb::RED, width: 1 });
        }
        for (r, pts) in &w.phase_ends {
            layers.push(Layer::Points { points: pts.clone(), color: colours[r].0, radius: 0.04 });
        }
        layers.push(Layer::Points { points: w.aborts.clone(), color: ABORT, radius: 0.05 });
        layers.push(Layer::Points { points: w.own_rule.clone(), color: OWN_RULE, radius: 0.07 });
        layers.push(Layer::Points { points: w.trap_falls.clone(), color: TRAP_FALL, radius: 0.07 });
        for layer in &layers {
            draw_layer(&panel, &canvas, layer, &name)?;
        }
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_land_in_their_window_by_kind() {
        let dir = std::env::temp_dir().join(format!("rsa-phase-ends-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let lines = [
            r#"{"step":10,"event":"phase_switch","from":"reset","to":"forward","reason":"returned","state":[4.5,2.5,0,0]}"#,
            r#"{"step":20,"event":"phase_switch","from":"forward","to":"reset","reason":"t_forward","state":[1,1,0,0]}"#,
            r#"{"step":60,"event":"phase_switch","from":"reset","to":"reset","reason":"reset_retry","state":[3.9,2.9,0,0]}"#,
            r#"{"step":70,"event":"manual_reset","cause":"rule:lnt_reset_failed","total":1,"state":[3.9,2.9,0,0]}"#,
            r#"{"step":80,"event":"manual_reset","cause":"irreversible","total":2,"state":[4.5,0.5,0,0]}"#,
            r#"{"step":90,"event":"abort","psi":-3.0,"lambda3":-2.0,"state":[2,2,0,0]}"#,
            r#"{"step":95,"event":"phase_switch","from":"reset","to":"forward","reason":"returned"}"#,
            r#"{"step":99,"event":"phase_swi"#,
        ];
        std::fs::write(dir.join("events.jsonl"), lines.join("\n")).unwrap();
        let w = read_phase_ends(&dir, 100, 2).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!((w[0].from, w[0].to, w[1].from, w[1].to), (1, 50, 51, 100));
        assert_eq!(w[0].phase_ends.get("returned"), Some(&vec![[4.5, 2.5]]));
        assert_eq!(w[0].phase_ends.len(), 1, "a forward phase's end is not drawn");
        assert_eq!(w[1].phase_ends.get("reset_retry"), Some(&vec![[3.9, 2.9]]));
        assert_eq!(w[1].own_rule, vec![[3.9, 2.9]]);
        assert_eq!(w[1].trap_falls, vec![[4.5, 0.5]]);
        assert_eq!(w[1].aborts, vec![[2.0, 2.0]]);
        assert!(!w[1].phase_ends.contains_key("returned"), "a switch without a state has no point");
    }
}
