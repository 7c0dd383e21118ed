#!/usr/bin/python3
"""The skill-discovery pipeline of bench/discovery_bench.cc in numpy + scikit-learn.

Same steps and settings as lotus's defaults: BUDS agglomeration per demo (10-frame windows, cosine
distance of mean-pooled footprints + 0.2 * (len_a + len_b) / nodes, then the depth or count cut),
mean-pooled segment vectors, sklearn SpectralClustering on an rbf affinity (gamma = 1 / median
squared distance) for K = 2..10 with sklearn's silhouette_score (cosine) choosing K, merging of
adjacent same-skill segments, and the serial silhouette assignment (threshold 0.1) for the new
demos. Prints {"seconds": [...], "k": K, "skills": n, "segments": n} as JSON.

  /usr/bin/python3 bench/peers/discovery_peer.py --features F.npy --base 50 [--reps 5] [--cut depth|count]
"""
import argparse
import json
import time

import numpy as np
from sklearn.cluster import SpectralClustering
from sklearn.metrics import pairwise_distances, silhouette_score


def segment(frames, window=10, penalty=0.2, cut="depth", segments=8):
    t = len(frames)
    n_leaves = t // window
    bounds = [(j * window, t if j + 1 == n_leaves else (j + 1) * window) for j in range(n_leaves)]
    sums = [frames[s:e].sum(0, dtype=np.float64) for s, e in bounds]
    nodes = list(range(n_leaves))  # active node ids
    tree = {i: (s, e, None, None) for i, (s, e) in enumerate(bounds)}
    history = []

    def dist(a, b):
        return 1.0 - a @ b / (np.linalg.norm(a) * np.linalg.norm(b))

    d = [dist(sums[i], sums[i + 1]) for i in range(len(nodes) - 1)]
    next_id = n_leaves
    while len(nodes) > 1:
        lens = np.array([tree[i][1] - tree[i][0] for i in nodes], dtype=np.float64)
        score = np.array(d) + penalty * (lens[:-1] + lens[1:]) / len(nodes)
        b = int(np.argmin(score))
        a_id, b_id = nodes[b], nodes[b + 1]
        tree[next_id] = (tree[a_id][0], tree[b_id][1], a_id, b_id)
        history.append(next_id)
        nodes[b] = next_id
        del nodes[b + 1]
        sums[b] = sums[b] + sums[b + 1]
        del sums[b + 1]
        del d[b]
        if b > 0:
            d[b - 1] = dist(sums[b - 1], sums[b])
        if b < len(nodes) - 1:
            d[b] = dist(sums[b], sums[b + 1])
        next_id += 1
    root = nodes[0]
    if cut == "count":
        active = list(range(n_leaves))
        for m in history[: max(0, n_leaves - segments)]:
            s, e, l, r = tree[m]
            i = active.index(l)
            active[i] = m
            del active[i + 1]
        return [(tree[i][0], tree[i][1]) for i in active]
    frontier = [root]
    if tree[root][2] is not None:
        frontier = [tree[root][2], tree[root][3]]  # segment_scale 1: the root's two children
    return [(tree[i][0], tree[i][1]) for i in frontier]


def vectors(frames_of, pieces):
    return np.stack([frames_of[p[0]][p[1]:p[2]].mean(0) for p in pieces]).astype(np.float32)


def merge(pieces, labels):
    out = []
    for p, l in zip(pieces, labels):
        if out and out[-1][0] == p[0] and out[-1][3] == l and out[-1][2] == p[1]:
            out[-1] = (p[0], out[-1][1], p[2], l)
        else:
            out.append((p[0], p[1], p[2], l))
    return out


def discover(feats, n_base, cut, segments, seed=1):
    base = [(d, s, e) for d in range(n_base) for s, e in segment(feats[d], cut=cut, segments=segments)]
    x = vectors(feats, base)
    dcos = pairwise_distances(x, metric="cosine")
    sq = pairwise_distances(x, metric="sqeuclidean")
    gamma = 1.0 / np.median(sq[np.triu_indices(len(x), 1)])
    aff = np.exp(-gamma * sq)
    best = (-np.inf, None, None)
    for k in range(2, min(10, len(x) - 1) + 1):
        labels = SpectralClustering(n_clusters=k, affinity="precomputed", assign_labels="kmeans", n_init=10,
                                    random_state=seed + k).fit_predict(aff)
        s = silhouette_score(dcos, labels, metric="precomputed")
        if s > best[0]:
            best = (s, k, labels)
    _, k, labels = best
    merged = merge(base, labels)
    old = vectors(feats, merged)
    old_labels = np.array([m[3] for m in merged])
    # Lifelong stage: serial silhouette assignment of the new demos' segments.
    new = [(d, s, e) for d in range(n_base, len(feats)) for s, e in segment(feats[d], cut=cut, segments=segments)]
    xn = vectors(feats, new)
    d_old = pairwise_distances(xn, old, metric="cosine")
    d_new = pairwise_distances(xn, metric="cosine")
    n_skills = k
    sums = np.zeros((len(new), k + len(new)))
    count = np.zeros(k + len(new))
    for i, l in enumerate(old_labels):
        sums[:, l] += d_old[:, i]
        count[l] += 1
    new_labels = []
    for j in range(len(new)):
        means = np.where(count[:n_skills] > 0, sums[j, :n_skills] / np.maximum(count[:n_skills], 1), np.inf)
        order = np.argsort(means)
        a, b = means[order[0]], means[order[1]]
        s = (b - a) / max(a, b) if max(a, b) > 0 else 0.0
        label = int(order[0])
        if s < 0.1:
            label = n_skills
            n_skills += 1
        new_labels.append(label)
        count[label] += 1
        sums[j + 1:, label] += d_new[j + 1:, j]
    merged_new = merge(new, new_labels)
    vectors(feats, merged_new)
    return k, n_skills, len(merged) + len(merged_new)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--features", required=True)
    ap.add_argument("--base", type=int, required=True)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--cut", default="depth", choices=["depth", "count"])
    ap.add_argument("--segments", type=int, default=8)
    a = ap.parse_args()
    feats = np.load(a.features)
    seconds = []
    for r in range(a.reps + 1):
        t0 = time.perf_counter()
        k, skills, segs = discover(feats, a.base, a.cut, a.segments)
        if r > 0:
            seconds.append(time.perf_counter() - t0)
    print(json.dumps({"seconds": seconds, "k": int(k), "skills": int(skills), "segments": int(segs)}))


if __name__ == "__main__":
    main()
