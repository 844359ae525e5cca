//! `rsa diagnose`'s AUC and Brier score against scikit-learn's `roc_auc_score` and
//! `brier_score_loss` on tied, imbalanced data (skipped without python3, numpy and scikit-learn).

use approx::assert_abs_diff_eq;
use rsa::core::{stream, uniform};
use rsa::diagnose::{brier_score, roc_auc};

#[test]
fn auc_and_brier_match_scikit_learn() {
    let ok = std::process::Command::new("python3").args(["-c", "import sklearn, numpy"]).output();
    if !ok.map(|o| o.status.success()).unwrap_or(false) {
        println!(
            "SKIPPED auc_and_brier_match_scikit_learn: python3 with numpy and scikit-learn not available"
        );
        return;
    }
    let mut rng = stream(4, "data");
    // Scores on a coarse grid (many ties), positives rarer and shifted up.
    let (mut p, mut y) = (vec![], vec![]);
    for _ in 0..2000 {
        let pos = uniform(&mut rng, 0.0, 1.0) < 0.15;
        let raw = uniform(&mut rng, 0.0, 1.0) * 0.7 + if pos { 0.3 } else { 0.0 };
        p.push((f64::from(raw) * 20.0).round() / 20.0);
        y.push(pos);
    }
    let dir = std::env::temp_dir().join(format!("rsa_diagnose_sklearn_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("scores.csv");
    let text: String = p.iter().zip(&y).map(|(p, y)| format!("{p},{}\n", u8::from(*y))).collect();
    std::fs::write(&csv, text).unwrap();
    let script = format!(
        "import numpy as np\nfrom sklearn.metrics import roc_auc_score, brier_score_loss\n\
         d = np.loadtxt(r'{}', delimiter=',')\n\
         print(repr(float(roc_auc_score(d[:, 1], d[:, 0]))), repr(float(brier_score_loss(d[:, 1], d[:, 0]))))\n",
        csv.display()
    );
    let out = std::process::Command::new("python3").args(["-c", &script]).output().unwrap();
    std::fs::remove_dir_all(&dir).ok();
    assert!(out.status.success(), "python failed: {}", String::from_utf8_lossy(&out.stderr));
    let reference: Vec<f64> =
        String::from_utf8_lossy(&out.stdout).split_whitespace().map(|v| v.parse().unwrap()).collect();
    let (auc, brier) = (roc_auc(&p, &y).unwrap(), brier_score(&p, &y).unwrap());
    println!("AUC {auc} vs sklearn {}, Brier {brier} vs sklearn {}", reference[0], reference[1]);
    assert_abs_diff_eq!(auc, reference[0], epsilon = 1e-12);
    assert_abs_diff_eq!(brier, reference[1], epsilon = 1e-12);
}
