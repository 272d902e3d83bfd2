#!/usr/bin/python3
"""Trains a boosted leg classifier from the training rows
`attention-train legs --features-csv` writes, with scikit-learn's
HistGradientBoostingClassifier, and exports the trees as flat node arrays in an OpenCV
FileStorage YAML map `leg_gbm` that core/people/leg_detector.cpp walks (no Python at run
time). Deterministic (no subsampling, no early stopping). Not shipped: at the same
false detections on unseen negative_2 scans it found no more positive_6 legs than the
shipped random forest (docs/eval/legs.md, "Tried and dropped"); kept to reproduce that.

  attention-train legs --features-csv /tmp/rows.csv --out /tmp/rf.yaml   # rows of positives 1-4, 6 + negative_2
  tools/train/legs_gbm.py --features /tmp/rows.csv --out /tmp/gbm.yaml
  attention-eval legs --model /tmp/gbm.yaml

--holdout-negatives F leaves out the last fraction F of negative_2's rows (in bag order) and
reports the false detections on them (out of sample) on stderr. Result JSON on stdout.
Needs python3-sklearn (Debian: apt-get install python3-sklearn; run with /usr/bin/python3)."""
import argparse, csv, json, math, sys

FEATURES = ['points', 'std_centroid', 'mean_dev_median', 'jump_prev', 'jump_next', 'width', 'linearity',
            'circularity', 'radius', 'boundary_length', 'boundary_regularity', 'mean_curvature',
            'mean_angular_diff', 'range']
FEATURE_VERSION = 2  # core/people/scan_segments.hpp kLegFeatureVersion


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--features', required=True, help='CSV from attention-train legs --features-csv')
    ap.add_argument('--out', required=True, help='model file to write (OpenCV FileStorage YAML)')
    ap.add_argument('--iterations', type=int, default=150)
    ap.add_argument('--learning-rate', type=float, default=0.1)
    ap.add_argument('--leaves', type=int, default=15)
    ap.add_argument('--l2', type=float, default=1.0)
    ap.add_argument('--positive-weight', type=float, default=3.0, help='class weight of legs vs non-legs')
    ap.add_argument('--holdout-negatives', type=float, default=0.0)
    ap.add_argument('--threshold', type=float, default=0.3, help='detection threshold for the summary')
    a = ap.parse_args()
    try:
        import numpy as np
        from sklearn.ensemble import HistGradientBoostingClassifier
    except ImportError as e:
        sys.exit('legs_gbm.py: error: %s (apt-get install python3-sklearn)' % e)

    X, y, src = [], [], []
    with open(a.features) as f:
        r = csv.DictReader(f)
        missing = [c for c in FEATURES + ['label', 'source'] if c not in (r.fieldnames or [])]
        if missing:
            sys.exit('legs_gbm.py: error: %s lacks columns %s' % (a.features, ','.join(missing)))
        for row in r:
            X.append([float(row[c]) for c in FEATURES])
            y.append(1 if int(row['label']) > 0 else 0)
            src.append(row['source'])
    X = np.array(X, dtype=np.float32).astype(np.float64)  # the detector's features are float
    y = np.array(y)
    src = np.array(src)
    hold = np.zeros(len(y), dtype=bool)
    if a.holdout_negatives > 0:
        neg = np.where(src == 'negative_bag')[0]
        hold[neg[int(len(neg) * (1 - a.holdout_negatives)):]] = True
    m = HistGradientBoostingClassifier(max_iter=a.iterations, learning_rate=a.learning_rate,
                                       max_leaf_nodes=a.leaves, l2_regularization=a.l2,
                                       class_weight={0: 1.0, 1: a.positive_weight}, early_stopping=False,
                                       random_state=42)
    m.fit(X[~hold], y[~hold])

    feature, left, right, threshold, value, roots = [], [], [], [], [], []
    for pred in m._predictors:
        nodes = pred[0].nodes
        base = len(feature)
        roots.append(base)
        for n in nodes:
            leaf = bool(n['is_leaf'])
            if not leaf and n['is_categorical']:
                sys.exit('legs_gbm.py: error: categorical split (not supported by the detector)')
            feature.append(-1 if leaf else int(n['feature_idx']))
            left.append(-1 if leaf else base + int(n['left']))
            right.append(-1 if leaf else base + int(n['right']))
            threshold.append(0.0 if leaf else float(n['num_threshold']))
            value.append(float(n['value']) if leaf else 0.0)
    baseline = float(np.ravel(m._baseline_prediction)[0])

    # the exported walk must give scikit-learn's own raw scores
    def walk(x):
        s = baseline
        for r0 in roots:
            i = r0
            while feature[i] >= 0:
                i = left[i] if x[feature[i]] <= threshold[i] else right[i]
            s += value[i]
        return s
    idx = np.linspace(0, len(y) - 1, 500).astype(int)
    ref = m.decision_function(X[idx])
    err = max(abs(walk(X[i]) - ref[k]) for k, i in enumerate(idx))
    if err > 1e-9:
        sys.exit('legs_gbm.py: error: exported trees differ from scikit-learn by %g' % err)

    def seq(v, fmt):
        return '[' + ', '.join(fmt % x for x in v) + ']'
    with open(a.out, 'w') as f:
        f.write('%YAML:1.0\n---\n')
        f.write('# Boosted leg classifier, tools/train/legs_gbm.py from %s (%d rows).\n' % (a.features.split('/')[-1], int((~hold).sum())))
        f.write('leg_gbm:\n')
        f.write('   feature_version: %d\n   feature_count: %d\n' % (FEATURE_VERSION, len(FEATURES)))
        f.write('   iterations: %d\n   learning_rate: %r\n   leaves: %d\n   l2: %r\n   positive_weight: %r\n' %
                (a.iterations, a.learning_rate, a.leaves, a.l2, a.positive_weight))
        f.write('   baseline: %.17g\n' % baseline)
        f.write('   roots: %s\n' % seq(roots, '%d'))
        f.write('   feature: %s\n' % seq(feature, '%d'))
        f.write('   left: %s\n' % seq(left, '%d'))
        f.write('   right: %s\n' % seq(right, '%d'))
        f.write('   threshold: %s\n' % seq(threshold, '%.17g'))
        f.write('   value: %s\n' % seq(value, '%.17g'))
    p = m.predict_proba(X)[:, 1]
    d = p >= a.threshold
    out = {'model': a.out, 'rows': int((~hold).sum()), 'positives': int(y[~hold].sum()), 'trees': len(roots),
           'nodes': len(feature), 'train_precision': float((d & (y == 1) & ~hold).sum() / max(1, (d & ~hold).sum())),
           'train_recall': float((d & (y == 1) & ~hold).sum() / max(1, (y[~hold] == 1).sum()))}
    if hold.any():
        out['holdout_negative_rows'] = int(hold.sum())
        out['holdout_false_detections'] = int((d & hold).sum())
    print(json.dumps(out))


if __name__ == '__main__':
    main()
